# 15 deg swept untapered plate wing, aluminium: the wing of the paper's Table 5
# (M = 1.3 case), Tuovila & McCarty 1955 (NASA TN D-1824, model A).
# Geometry: paper section 5.2 and Fig. 6, and the Nastran deck
#   data/nastran/ha145_15deg_swept_wing/ha145_structure_aluminium.bdf (README there):
#   2.0 in chord measured normal to the leading edge = 2.0 / cos 15 deg = 2.07055 in
#   streamwise (deck GRID 9 at x = 0.258819 = 2.07055 / 8), semispan 5.5251 in (deck GRID 8),
#   0.041 in plate (deck PSHELL), edges bevelled to zero thickness over the first and last
#   eighth of the chord (paper: "beveled 1/4 in" of the 2 in normal chord; deck corner
#   thicknesses 0 on the LE and TE rows, 0.041 on the 1/8 and 7/8 chord rows).
name: ha145_aluminium
units:
  length: in
  stress: psi
  density: lbf-s^2/in^4
planform:
  root_chord: 2.07055          # in, streamwise
  tip_chord: 2.07055           # in, untapered
  semispan: 5.5251             # in
  leading_edge_sweep_deg: 15.0
thickness:
  kind: plate
  max_thickness: 0.041         # in
  leading_edge_bevel: 0.125    # chord fraction: first eighth
  trailing_edge_bevel: 0.125   # chord fraction: last eighth
material:
  # deck MAT1: E = 9.2418e6 psi, G = 3.4993e6 psi (-> nu = E/(2G) - 1 = 0.32052),
  # weight density RHO = 0.097464 lb/in^3; mass density = RHO * PARAM WTMASS 0.0025901
  # = 0.097464 * 0.0025901 = 2.524415064e-4 lbf-s^2/in^4 (the deck's own mass density).
  youngs_modulus: 9.2418e6
  shear_modulus: 3.4993e6
  density: 2.524415064e-4
# Root support as the Nastran deck states it: SPC1 12345 on root grids 9 and 25 (1/8 and
# 7/8 chord), root grids 1, 17, 33 (LE, 1/2, TE) free. A clamped point is not a well-posed
# plate support (its frequencies fall without limit as the mesh is refined), so each deck
# grid becomes a clamped patch of finite width, chosen from the deck's own geometry and not
# from any frequency: centred on the grid (the support stays where the deck puts it) and
# reaching on each side half-way to the nearest other root grid of the deck. The deck's root
# grids are at 0, 1/8, 1/2, 7/8, 1 chord; the nearest to grid 9 is the LE grid 1/8 away, so
# 1/8 +- 1/16 = [0.0625, 0.1875]; likewise grid 25: 7/8 +- 1/16 = [0.8125, 0.9375].
# (docs/WING_SCHEMA.md "root_condition"; figures in test/test_structure_root_support.py.)
root_condition:
  kind: clamped_patches
  patches: [[0.0625, 0.1875], [0.8125, 0.9375]]    # root-chord fractions, all DOF fixed
structural_mesh:
  n_chord: 16                  # uniform 1/16 chord: bevel ends and patch ends on grid lines
  n_span: 24
aero_mesh:                     # direct-BEM flutter speed (Table 5 case) at 12 x 16 / 18 x 24 /
  n_chord: 18                  # 24 x 32: +5.0 / +2.5 / +1.5 % from the paper's (docs/PAPER_TABLES.md)
  n_span: 24
  clustering: uniform
# reference_chord omitted: the root (= streamwise) chord, 2.07055 in.
