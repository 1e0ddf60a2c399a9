# The Case 2 protocol study at the study's geometry and N: one deposition shared by every scene (so
# seed k is the same deposited packing in all of them), and the footing stopped at the first reach
# of 2a·p (approach until_force, the study's protocol) at push speeds 1 to 40 cm/s, beside the
# fix-then-rest variant and the footing held at 2a·p until rest. Rule protocol_study compares them
# against the speed → results/case2_protocols/tables/protocols.csv, protocol_steps.csv and
# figures/protocols.png (report: Case 2 protocols); docs/measurements/push-speed.md records the run.
# Cost here: 12 depositions (the frictionless deposition to rest dominates) and 8 × 12 footing
# stages (the held footing and 1 cm/s are the slow ones), hours on a workstation.
#   ./run.sh --configfile config/case2_protocols.yaml     → results/case2_protocols/report.html

study: case2_protocols    # everything this config makes goes under results/case2_protocols/

yade:
  executable: yade
  isolate_network: true

scenes:  # the study's Case 2 scene (config/shared/study_scenes.yaml) with the footing's protocol of each arm
  uf1:       {from: case2, seeds: &seeds {first: 1, count: 12}, simulation: {loading: {push_speed: 0.01, after_first_reach: stop}}, runtime_minutes: 60}
  uf2_5:     {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.025, after_first_reach: stop}}}
  uf5:       {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.05, after_first_reach: stop}}}
  uf10:      {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.1, after_first_reach: stop}}}
  uf20:      {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.2, after_first_reach: stop}}}
  uf40:      {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.4, after_first_reach: stop}}}
  uf5_rest:  {from: case2, seeds: *seeds, simulation: {loading: {push_speed: 0.05, after_first_reach: rest}}}
  push_held: {from: case2, seeds: *seeds, simulation: {loading: {approach: push, push_speed: null, after_first_reach: null}}, runtime_minutes: 120}

studies:
  protocols:
    scenes: [uf1, uf2_5, uf5, uf10, uf20, uf40, uf5_rest, push_held]

analysis:
  application: {scene: uf5}
