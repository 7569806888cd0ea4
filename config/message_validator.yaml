# message_validator parameters, each with its default (docs/nodes/message_validator.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
kind: grid                    # what ~input carries: grid (OccupancyGrid), cloud (PointCloud2) or image (one of grid, cloud, image)
fields: [x, y, z]             # cloud fields to require (kind: cloud) (a non-empty list of field names)
