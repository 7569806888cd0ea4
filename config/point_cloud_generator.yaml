# point_cloud_generator parameters, each with its default (docs/nodes/point_cloud_generator.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
backend: ''                   # empty: the backend of ~weights (see *Detection backends*); or builtin, onnx, ultralytics, which must fit the file (a mismatch stops the node naming both parameters) (one of builtin, onnx, ultralytics, or empty (the backend of ~weights))
weights: ''                   # the weights file: .onnx (onnx), an ultralytics .pt (ultralytics) or a builtin checkpoint .pt (builtin); empty: <package>/models/person_detector.pt, for backend builtin or empty only (onnx and ultralytics need a file)
confidence: 0.3               # detection score threshold (in (0, 1))
iou_thresh: 0.5               # NMS overlap (in (0, 1])
max_detections: 300           # boxes per image; below 100 a warning says it is unsafe: the people beyond that many boxes in a crowd get no point (the authors' 10 does that) (>= 1)
img_size: 640                 # network input: the longest image side (builtin; 640 keeps a 640x480 image as it is), the letterbox square of a dynamic-size ONNX export or of ultralytics (a static ONNX export uses its own size) (a multiple of 32 in [32, 4096])
device: cpu                   # cpu or cuda (builtin: torch; onnx: needs onnxruntime-gpu; ultralytics); a GPU index (an int, the authors' device: 0) is deprecated: read as cuda when torch sees a CUDA device, else as cpu, with one warning saying which (cpu, cuda or a GPU index (int >= 0, read as cuda))
half: false                   # float16 inference: builtin and ultralytics on cuda, onnx with a float16 export
classes: [0]                  # class ids kept by the YOLOv8 backends (person is 0 in COCO and in the usual Okutama exports); [] keeps every class; the builtin model has one class (a list of class ids >= 0 (empty: all classes))
threads: 2                    # torch CPU threads (>= 0 (0: torch's default))
max_stereo_skew: 0.02         # s: left/right stamps further apart are not matched (>= 0 s)
min_range: 1.0                # m, nearest plausible depth along the optical axis (> 0)
max_range: 60.0               # m, farthest plausible depth (> ~min_range)
ground_fallback: true         # place unmatched and untriangulated detections on the ground plane through tf
fallback_height: 0.85         # m: height above the ground plane of a fallback point (a person's mid-height) (in [0, 3] m)
ground_frame: map             # the frame whose z = ground_z plane is the ground (a non-empty frame name)
ground_z: 0.0                 # m, the ground's height in ground_frame: fallback points and the point_heights band are measured from it (finite, |z| <= 10 km)
point_heights: [-1.0, 3.0]    # m above the ground plane (through tf): a triangulated point outside is implausible (people stand on the ground; a wrong disparity puts the point metres along its ray) and its detection goes to the ground fallback; no check without the transform ([lowest, highest] m above the ground, lowest < highest)
publish_image: false          # publish the annotated image on ~image
camera_convention: optical    # optical (z forward, x right, y down) or body (x forward, y left, z up): the convention of the images' frame (one of optical, body)
max_stamp_lead: 1.0           # s: images stamped further ahead of now are dropped (before any tf lookup) (>= 0 s)
max_stamp_age: 30.0           # s: images stamped further behind now are dropped (> 0 s)
row_tolerance: 5.0            # px: epipolar row tolerance of box centres (and the margin of the disparity range); two detections of one person differ by a few pixels (> 0)
size_weight: 1.0              # matching cost weight of the box size ratio (>= 0)
appearance_weight: 1.0        # matching cost weight of the mean-colour difference (>= 0)
refine_search: 6.0            # px: disparity correlation window around the box-centre disparity (clipped to the disparities of [min_range, max_range]) (in [0, 20] px)
queue_size: 5                 # images per side waiting for their partner (>= 1)
