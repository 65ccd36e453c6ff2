// a 40 mm x 20 mm r-z section drawn in the xz plane is ihc's usual input; here xy
lc = 0.01;
Point(1) = {0, 0, 0, lc}; Point(2) = {0.04, 0, 0, lc}; Point(3) = {0.04, 0.02, 0, lc}; Point(4) = {0, 0.02, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Curve("bottom") = {1}; Physical Curve("top") = {3};
Physical Surface("asphalt") = {1};
