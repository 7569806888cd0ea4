# Ground-truth people at one instant.
std_msgs/Header header
Person[] people
