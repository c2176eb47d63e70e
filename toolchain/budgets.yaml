# Instruction budgets per stage (issue 14; `cellguard audit`, CTest test instruction_budgets).
# Counted by callgrind (tests/bench/instruction_budgets.sh): instructions executed per unit of
# work, repeatable to the instruction on this shared VM where wall-clock times are not. CI fails
# when a stage exceeds its budget. A budget is a regression guard on the code's cost, not a
# real-time guarantee (that needs the target host: `cellguard rt-check --measure`).
#
# How the headroom was chosen: each budget is the count measured when it was set plus a margin
# for what changes a count without changing the design — the compiler, Eigen or OpenCV version,
# OpenCV's run-time SIMD dispatch — and no more, so that real growth shows. A change that
# deliberately adds work to a stage (e.g. SSM over every capsule) raises its budget in the same
# commit, with the new measured figure and the reason here.
stages:
  core_step:
    budget: 146000
    measured: 130904       # one full supervisor step, 16 obstacles, 2 persons x 15 joints
    # 130,151 -> 130,904 (+0.6 %): review of the gated term, a restart moving keeps its run-ahead as position uncertainty until the next accepted measurement, a gated offset reaches from the prediction to now; worst case 1,809,772 -> 1,811,181
    # 128,431 -> 130,151 (+1.3 %): issue 9 (hand thrust), the tracker's restart moving after gated measurements and the SSM's gated-measurement term (Z_d + the displacement where it may be a motion; JointEstimate/HumanPrimitive carry it); worst case 1,806,124 -> 1,809,772; tests/bench/callgrind_core.sh build/ci 2000 OUT full / 300 OUT worst
    # 127,629 -> 128,431 (+0.6 %): issue 15, the unseen-hand rule (views.cpp unseen_hands / is_unseen_hand: this scene's persons have both hands, so it builds their reach and skips them); SSM worst case 1,806,231 -> 1,806,124 (its blobs are capacity-flagged humans, which skip the rule); the rule's own worst case (scene "hands": 8 persons without hands, 16 blobs beyond reach) 1,697,501, of which the rule 204,416 (1,493,085 with it off); tests/bench/callgrind_core.sh build/ci 2000 OUT full / 300 OUT worst / 300 OUT hands
    # 128,319 -> 127,629 (-0.5 %): review, the Kinect-only hazard skips persons a camera obstacle already explains and no longer keeps the unread planar distance
    # 127,914 -> 128,319 (+0.3 %, same build): issue 9 session 6 (i9d), the Kinect-only hazard classed by the highest part within rho (a class per valid joint); worst case 1,805,316 -> 1,806,231; tests/bench/callgrind_core.sh build/ci 2000 OUT full / 300 OUT worst
    # 123,304 (main 7528d08, same build) -> 127,914 (+3.7 %): issue 9 session 5 (i9c), S_p for a stop braking along the path (speed bound, map gains, the speed limit); worst case 1,715,611 -> 1,805,316 (+5.2 %); tests/bench/callgrind_core.sh build/ci 2000 OUT full / 300 OUT worst
    # 122,572 -> 123,484 (+0.7 %, same build flags): issue 9 session 5, the Kinect-only hazard on every joint's body surface (part radius per joint)
    headroom: "+19 %: core is Eigen-only code of this repository; its count moves only with the compiler and Eigen (a few %) or with core's own changes"
    # raised 50,242 -> 122,569 (budget 60,000 -> 146,000) by design: issue 9's SSM on every human point (joints and bones) x every robot point (TCP and link capsules), two constraints per pair (101,412), and issue 15's re-planner and head-trigger gate (+21,157). Worst case (8 persons, 16 human blobs, 8 links): 1,241,665, tests/bench/callgrind_core.sh BUILD 300 OUT worst
  camera_frame:
    budget: 8500000
    measured: 7129440      # one 1280x960 grey frame through the global-vision pipeline
    # 6,547,850 -> 7,129,440 (+8.9 %) by issue 15's background upkeep and lighting gain (same binary, CELLGUARD_BENCH_CAMERA_LEARNED_ONCE=1 for the former); budget unchanged
    headroom: "+31 %: most of it is OpenCV (pyrDown, absdiff, Otsu, morphology, contours), whose count depends on its version and on the SIMD path it dispatches to at run time"
  depth_frame:
    budget: 30000000
    measured: 25131893     # one 640x480 real depth frame (shared data skeltrack-depth) through the extractor
    headroom: "+19 %: the extractor is this repository's code on fixed real frames; compiler changes only"
  dds_mapping:
    budget: 3000
    measured: 2399         # one tick: SafetyState + VelocityOverride to wire, RobotState (6 capsules) from wire
    headroom: "+25 %: tiny, so a few added fields are a large fraction; 3,000 instructions is still far below a microsecond"
    # raised 791 -> 2,399 (budget 1,000 -> 3,000) by design: issue 9's robot-state capsules carry both end points' velocities and 3x3 velocity maps (CONVENTIONS 2), and issue 13/15 added diagnostics fields (delays, invalid records by reason)
