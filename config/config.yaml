# Default workstation ensemble: both cases of docs/science.md at the study's geometry and N, and a
# Case 1 packing sample 3 m wide (the study's is 10 m: config/paper.yaml).
# Every scene has three parts:
#   seeds:       which packings to make (first, count)
#   simulation:  the physics YADE builds and runs (schema: workflow/schemas/simulation.schema.yaml);
#                it is the run's identity (scene.json, config_hash): a change reruns the scene's packings
#   measurement: what the extraction measures in each packing (control points, bands, V^c)

study: default            # everything this config makes goes under results/default/

yade:
  executable: yade          # Debian's yade (2023.02a); runs under /usr/bin/python3
  isolate_network: true     # run YADE in its own network namespace: YADE always opens an XMLRPC
                            # and a telnet port; there they are unreachable from the host
  progress_interval_s: 10.0 # seconds between YADE's progress lines (a print setting: changing it reruns nothing)

# The scenes start from the study's (config/shared/study_scenes.yaml: grains, footing, control points, written
# there once) and say only what they change.
scenes:
  case1:
    from: case1
    seeds: {first: 1, count: 16}  # ~1-2.5 min each here, on the core Case 2 leaves (docs/measurements/default-run.md)
    measurement:
      mirror: false
  case2:
    from: case2                   # the study's protocol: pushed at 5 cm/s to the first reach of 2a·p, then held under 2a·p for 4 round trips of the load's wave
    seeds: {first: 1, count: 8}   # N = 5000 Case 2 packings: 111 000-269 000 steps of deposition to rest each (12 seeds), 5-70 CPU-min here with the host's load (docs/measurements/default-run.md)
    runtime_minutes: 90           # its time limit (the longest of 12 depositions, 268 600 steps, took 29 min here), and its priority: the long depositions start first
    snapshots: {seeds: [1], footing: {frames: 20}}  # seed 1's push and hold as a ParaView movie, 20-40 frames (vtk/1_footing.pvd; docs/running.md, "Looking at a packing: ParaView"); cost: bench/RESULTS.md, "Snapshots"
  packing:
    from: case1
    seeds: {first: 1, count: 1}   # one packing: L = 3 m, N = 15 000 took 350 CPU-s here (docs/measurements/default-run.md)
    runtime_minutes: 40           # its time limit and priority: it starts before the short case1 packings
    simulation:
      n_particles: 15000      # 3 x the N of case1 in a 3 x wider box: the same depth (H = 0.485 m measured)
      box_width: 3.0          # L [m]: a band of ~280 grains at h_O (the study's packing sample is 10 m)
    measurement:
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.2}
