# Running evaluation of a mission against ground truth.
std_msgs/Header header
float64 iou                       # Eq. 5: occupied cells of occupancy_output vs inflated ground truth
float64 iou_observed              # Eq. 5 over the cells occupancy_output has observed (not unknown)
float64 valid_percentage          # % of landing candidates that are truly free
uint32 land_points                # landing candidates in the last occupancy_output
float64 nearest_person_distance   # m, vehicle to nearest person now (horizontal)
float64 touchdown_distance        # m, at touchdown; NaN before
bool landed
bool success                      # landed and touchdown_distance >= safety radius
float64 targets_valid_percentage  # % of Debug_Landing_Targets at least the safety radius from every person
float64 min_descent_distance      # m, smallest nearest_person_distance during the descent; NaN before
