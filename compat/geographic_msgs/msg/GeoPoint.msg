# A geographic point on the WGS 84 ellipsoid.
float64 latitude   # degrees, north positive
float64 longitude  # degrees, east positive
float64 altitude   # m above the WGS 84 ellipsoid (NaN if unknown)
