# The optics module is being built.
