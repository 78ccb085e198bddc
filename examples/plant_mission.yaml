# A shift on a 50 m x 50 m plant floor (plant seed 3, 0.1 m cells): two robots carry eight oil
# samples from their sampling points through their assay chains at four testing stations.
# Times in seconds from the start of the shift; cells [x, y] on the map.
name: plant-shift
seed: 0
map:
  plant: {seed: 3, size_m: 50, resolution_m: 0.1}
shift_s: 1800             # a half-hour run: one robot alone would need about 2100 s
robots:
  count: 2
  start: [20, 20]          # the sample room, where both robots park
  capacity: 3              # sample bottles per carrier
  robot: {max_speed_mps: 0.8, max_accel_mps2: 0.5, max_decel_mps2: 1.0}
stations:
  - {name: density,     cell: [250, 250], service_s: 60}
  - {name: viscosity,   cell: [440, 250], service_s: 120}
  - {name: water,       cell: [250, 440], service_s: 90}
  - {name: sulfur,      cell: [150, 150], service_s: 150}
samples:
  - {name: crude-A,  pickup: [480, 20],  ready_s: 0,    deadline_s: 600,  load: 1, assays: [density, viscosity]}
  - {name: crude-B,  pickup: [20, 480],  ready_s: 0,    deadline_s: 500,  load: 1, assays: [water, density]}
  - {name: diesel-1, pickup: [396, 103], ready_s: 120,  max_age_s: 900,   load: 1, assays: [sulfur]}
  - {name: diesel-2, pickup: [100, 397], ready_s: 300,  max_age_s: 900,   load: 1, assays: [sulfur, density]}
  - {name: naphtha,  pickup: [480, 480], ready_s: 600,  deadline_s: 1500, load: 1, assays: [viscosity, water]}
  - {name: resid,    pickup: [350, 339], ready_s: 900,  deadline_s: 1700, load: 2, assays: [viscosity]}
  - {name: kero,     pickup: [250, 60],  ready_s: 1200, deadline_s: 2000, load: 1, assays: [density, sulfur, water]}
  - {name: slop,     pickup: [71, 250],  ready_s: 1500, deadline_s: 2100, load: 1, assays: [water]}
