# cablebot tolerance --tolerances: a number is a normal standard deviation, [lo, hi] a uniform
# range; both are deviations added to the routing file's value (docs/tolerance.md).
tolerances:
  pull_mm: 0.1    # every held cable's pull, mm
