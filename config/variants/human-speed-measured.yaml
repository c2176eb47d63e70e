# Cell override for the HIL rig (`cellguard-hil run ... --config config/cell.yaml --cell-override
# config/variants/human-speed-measured.yaml`): the shipped cell with SSM on the tracker's measured
# human speed instead of ISO 13855's constant one (SPEC §7). CI runs every people scenario once
# more with it (toolchain/test.sh), so both models are held to the truth.
ssm:
  human_speed: measured
