# Eight basic-kinematic gliders dropped every 60 s onto the example site's
# row of targets (site.yaml: GEBCO-style bathymetry, a Copernicus-style
# current field with the tide, a CTD cast's sound speed), steered by the
# study's proportional angle law on fixes from the ship's shared USBL.
# `fleet run sites/example/row_of_8` runs it from anywhere after
# `pip install .`; the run also writes landings.geojson for a GIS.
# The study's law holds an angle, so it cannot reject a persistent current:
# on this site's current field every glider lands about 90 m east and 41 m
# north of its target (100 trials: bias 89.7 m east, 41.3 m north, RMS
# 98.9 m, none within 5 m). With `--set fleet.glider.control.law=kalman`,
# which estimates the current from its delayed fixes: RMS 5.0 m, bias 4.1 m
# west and 2.1 m south, 54 % within 5 m.
base: site.yaml
name: example-site-row-of-8
trials: 100
fleet:
  glider:
    count: 8
    model: basic
    dive_rate_mps: 1.0
    max_lateral_speed_mps: 0.5
    control:
      law: proportional_angle
      gain: 1.0
