cell: {name: ""}
loop: {period_ms: "1.0", priority: 100, realtime_mode: maybe}
danger: {rho_m: .nan, rho_m: 2}
link: {partition: "a*", domain_id: 231, security: {crypto: rot13, governence: x}}
robot_interface: {sim: {start_m: [0, 1], stop_decel_mps2: -1}}
unknown_section: {a: 1}
