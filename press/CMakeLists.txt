# The press module is not built yet.
