# Onboard attitude loop -> vehicle: commanded rotor forces.
Header header
float64[4] forces   # F1..F4 [N]; rotor 1 at +x, 2 at +y, 3 at -x, 4 at -y (DESIGN.md section 2)
