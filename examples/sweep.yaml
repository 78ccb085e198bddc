# petropath sweep examples/sweep.yaml --out results/sweep-example [--scheduler local|tcp://host:8786]
# Planners x parameter grids x maps x queries; relative paths are relative to this file.
name: example
seed: 7               # seeds the random queries and every sampling planner (recorded per trial)
repeats: 1            # timed runs per trial; the median time is recorded
planners:
  - planner: astar
    grid:
      max_turn_deg: [null, 45]       # plain A* and the paper's corner constraint
  - planner: jps
  - planner: theta_star
  - planner: rrt_connect
    options: {max_iterations: 2000, smooth: true}
maps:
  - plant: {seeds: {start: 0, stop: 3}, size_m: 10}    # three 100 x 100 plant maps
    queries:
      - corner                                         # (2, 2) -> (98, 98)
      - random: 4                                      # 4 seeded random pairs, same component
  - movingai: ../tests/data/movingai/arena.map
    queries:
      - scen: {limit: 6}                               # the first 6 lines of arena.map.scen
      - random: {count: 2, connected: false}           # any free pairs (no_path is a status)
