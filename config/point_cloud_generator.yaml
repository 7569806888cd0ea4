# point_cloud_generator defaults (docs/nodes/point_cloud_generator.md).
backend: ""               # "": from ~weights (.onnx: onnx, .pt: builtin or ultralytics) | builtin | onnx | ultralytics
weights: ""               # "": the builtin models/person_detector.pt
confidence: 0.3           # detection score threshold, (0, 1)
iou_thresh: 0.5           # NMS overlap, (0, 1]
max_detections: 300       # boxes per image
img_size: 640             # longest image side fed to the network (YOLOv8: letterbox square)
device: cpu               # cpu | cuda (a GPU index such as 0 is read as cuda, deprecated)
half: false               # float16 (cuda only)
classes: [0]              # class ids kept (YOLOv8 backends; COCO/Okutama person = 0); [] keeps all
threads: 2                # torch CPU threads (0: torch's default)
max_stereo_skew: 0.02     # s, left/right stamps further apart are not stereo-matched
row_tolerance: 5.0        # px, epipolar row tolerance of box centres (also the disparity-range margin)
min_range: 1.0            # m, nearest depth a match may have
max_range: 60.0           # m, farthest depth a match may have
size_weight: 1.0          # matching cost per unit of |log| box width and height ratio
appearance_weight: 1.0    # matching cost of the mean-colour difference (0..1 scaled)
refine_search: 6.0        # px, +- window of the sub-pixel disparity correlation around the box disparity
ground_fallback: true     # unmatched or implausible detections placed on the ground plane through tf
fallback_height: 0.85     # m above the ground plane where a box centre's ray is cut (a person's mid-height)
ground_frame: map         # frame whose z = ground_z plane is the ground
ground_z: 0.0             # m, height of the ground in ground_frame
point_heights: [-1.0, 3.0]  # m above the ground: triangulated points outside are implausible (wrong disparity)
publish_image: false      # annotated left image on ~image
queue_size: 5             # images per side waiting for their partner
camera_convention: optical  # optical: images' frame_id is the left optical frame; body: a camera body frame (x forward)
max_stamp_lead: 1.0       # s, images stamped further ahead of now are dropped (before any tf lookup)
max_stamp_age: 30.0       # s, images stamped further behind now are dropped
