# message_validator defaults (docs/nodes/message_validator.md): what to validate on ~input.
kind: grid          # grid | cloud | image
fields: [x, y, z]   # cloud fields to require (kind: cloud)
