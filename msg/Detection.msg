# One object found in one image by the person detector.
string class_name     # e.g. "person"
int32 class_id        # index in the detector's class list
float32 confidence    # [0, 1]
# Axis-aligned box in pixels (x right, y down), top-left and bottom-right corners.
float32 x_min
float32 y_min
float32 x_max
float32 y_max
