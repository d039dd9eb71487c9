# The fab module is not built yet.
