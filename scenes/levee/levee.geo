// The levee of levee.toml drawn by hand for the import path (levee_geo.toml): the same
// points, so the same lattice. Open in gmsh to see it: gmsh levee.geo
// x = 0 at the crest centre, y = 0 at the toe level.
Point(1) = {-13, 0, 0};    // toe_left
Point(2) = {13, 0, 0};     // toe_right
Point(3) = {3, 5, 0};      // crest_right
Point(4) = {0, 5, 0};      // crest_center
Point(5) = {-3, 5, 0};     // crest_left
Point(6) = {-23, -5, 0};
Point(7) = {23, -5, 0};
Point(8) = {23, 0, 0};
Point(9) = {-23, 0, 0};

Line(1) = {1, 2};          // interface embankment / foundation
Line(2) = {2, 3};          // right slope
Line(3) = {3, 4};          // crest
Line(4) = {4, 5};
Line(5) = {5, 1};          // left slope
Line(6) = {6, 7};          // base
Line(7) = {7, 8};          // right side
Line(8) = {8, 2};          // ground right of the levee
Line(9) = {1, 9};          // ground left of the levee
Line(10) = {9, 6};         // left side

Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Curve Loop(2) = {6, 7, 8, -1, 9, 10};
Plane Surface(2) = {2};

Physical Surface("embankment") = {1};
Physical Surface("foundation") = {2};
Physical Curve("base") = {6};
Physical Curve("left") = {10};
Physical Curve("right") = {7};
Physical Curve("surface") = {2, 3, 4, 5, 8, 9};
Physical Point("crest_center") = {4};
Physical Point("crest_left") = {5};
Physical Point("crest_right") = {3};
Physical Point("toe_left") = {1};
Physical Point("toe_right") = {2};
