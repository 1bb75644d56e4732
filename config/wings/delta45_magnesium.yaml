# 45 deg delta wing, magnesium: the wing of the paper's Table 4 and Fig. 7
# (Tuovila & McCarty 1955). The paper (section 5.2) gives: 45 deg leading-edge sweep,
# 6 in root chord, 0.034 in sheet, leading edge bevelled 1/8 in.
# Assumptions where the paper is silent (see docs/WING_SCHEMA.md, "Bundled wings"):
#  - planform: pointed tip and unswept trailing edge (a plain delta), so
#    semispan = root chord * tan(90 - 45 deg) = 6 in, area 18 in^2 per side, AR = 4;
#  - the 1/8 in bevel is measured normal to the leading edge, as the 15 deg wing's 1/4 in
#    bevel is (1/8 of its 2 in normal chord) -> 0.17678 in streamwise; trailing edge square
#    (the paper mentions only the leading-edge bevel);
#  - material: the magnesium of the 15 deg wing's deck
#    (data/nastran/ha145_15deg_swept_wing/ha145_structure_magnesium.bdf, MAT1):
#    E = 6.3604e6 psi, G = 2.5442e6 psi, RHO = 0.0626202 lb/in^3 weight density
#    * PARAM WTMASS 0.0025901 = 1.6219258002e-4 lbf-s^2/in^4 mass density;
#  - reference chord: the root chord, 6 in (the default, stated here explicitly).
name: delta45_magnesium
units:
  length: in
  stress: psi
  density: lbf-s^2/in^4
planform:
  root_chord: 6.0
  tip_chord: 0.0               # pointed tip
  semispan: 6.0                # unswept trailing edge
  leading_edge_sweep_deg: 45.0
thickness:
  kind: plate
  max_thickness: 0.034
  leading_edge_bevel_width: 0.125      # in, measured normal to the leading edge
  bevel_width_measured: normal_to_edge
  trailing_edge_bevel: 0.0             # square trailing edge
material:
  youngs_modulus: 6.3604e6
  shear_modulus: 2.5442e6
  density: 1.6219258002e-4
root_condition: clamped
structural_mesh:
  n_chord: 16
  n_span: 24
aero_mesh:
  n_chord: 12
  n_span: 16
  clustering: uniform
reference_chord: 6.0           # in, = root chord
