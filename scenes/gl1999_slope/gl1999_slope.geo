// Griffiths and Lane (1999) example 1 for the import path (gl1999_slope_geo.toml):
// x = 0 at the crest centre, y = 0 at the toe level (the base).
Point(1) = {-6, 0, 0};     // toe_left: the foot of the side behind the crest
Point(2) = {26, 0, 0};     // toe_right: the toe of the slope
Point(3) = {6, 10, 0};     // crest_right: the crest edge
Point(4) = {0, 10, 0};     // crest_center
Point(5) = {-6, 10, 0};    // crest_left

Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 1};

Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};

Physical Surface("slope") = {1};
Physical Curve("base") = {1};
Physical Curve("left") = {5};
Physical Curve("surface") = {2, 3, 4};
Physical Point("crest_center") = {4};
Physical Point("crest_left") = {5};
Physical Point("crest_right") = {3};
Physical Point("toe_left") = {1};
Physical Point("toe_right") = {2};
