# One landing candidate, in the frame of the enclosing message (map).
float64 x             # m
float64 y             # m
float64 distance      # m, from the search reference (vehicle, or home with land_to_base)
float64 clearance     # m, from the cell centre to the nearest occupied or unknown cell
