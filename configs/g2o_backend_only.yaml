# Backend only: a pose-graph file replayed through the Mapper as a pseudo-dataset
# (docs/plugins/g2o_graph.md). The chain edges keep the trajectory connected and
# initialised (graph_odometry); every other edge becomes a between factor
# (graph_edges). With the batch backend the final chi2 equals
# `omnimapper optimize configs/data/g2o_backend_only/synthetic_2d.g2o`.
#   omnimapper run configs/g2o_backend_only.yaml
#   omnimapper run configs/g2o_backend_only.yaml --dataset path/to/other.g2o   # any 2D g2o/TORO file
# For a 3D graph (EDGE_SE3:QUAT) also set mapper.dimension: 3.
# Writes omnimapper_output/g2o_backend_only/{trajectory.tum, graph.g2o, graph.dot, graph.json}.
dataset:
  type: g2o_graph
  path: data/g2o_backend_only/synthetic_2d.g2o   # relative to this file; --dataset overrides
  params:
    period: 1.0                 # s between consecutive vertex stamps (vertex i at i * period)

plugins:
  - type: graph_odometry        # pose source from the chain edges i -> i+1
    name: chain
    sensors: [graph]
  - type: graph_edges           # every other edge as a between factor
    name: edges
    sensors: [graph]
    params:
      robust: none              # or e.g. huber:1.0 (in standard deviations)

mapper:
  dimension: 2                  # 3 for VERTEX_SE3:QUAT / EDGE_SE3:QUAT graphs
  anchor: {mode: constant}      # hold the first pose: no extra factor in the chi2
  optimize_on_commit: false     # one batch solve at the end, as `omnimapper optimize`

backend:
  mode: batch

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/g2o_backend_only
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: graph, name: graph}

logging:
  level: info
