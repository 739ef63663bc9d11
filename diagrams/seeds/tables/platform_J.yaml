# J = dL/dX of seed 003 eq (1) at the flat pose, X = [roll rad, pitch rad, height m], row i for the
# muscle at a_i = 0, 120, 240 deg: [R sin a_i, -R cos a_i, 1], R = 0.2 m (emulator base/plate radius).
[[0, -0.2, 1], [0.17320508, 0.1, 1], [-0.17320508, 0.1, 1]]
