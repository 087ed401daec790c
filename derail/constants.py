"""Physical constants of the package, each defined once."""

#: standard gravity [m/s^2]: the conventional value (3rd CGPM, 1901; ISO 80000-3), the
#: weight of every body, the g of a record given in g and of every acceleration said in g
GRAVITY = 9.80665
