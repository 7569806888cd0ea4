# message_validator defaults (see README): what to validate on ~input.
kind: grid          # grid | cloud | image
fields: [x, y, z]   # cloud fields to require (kind: cloud)
