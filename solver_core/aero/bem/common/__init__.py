"""What both BEM formulations stand on: the frequency-domain kernels K1, K2 (eqs. 10–11),
the block lower-triangular solver of eq. 18, the operator cache and its memory check, the
planform grid and its elements in Prandtl–Glauert coordinates, and the planform force
matrices of eqs. 26–28 with the eq. 23 factor. Nothing here imports ``direct``,
``mean_plane`` or ``reference``."""
