# The scan module is not built yet.
