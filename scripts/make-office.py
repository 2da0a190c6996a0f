#!/usr/bin/env python3
"""Writes data/office/: a procedural open-plan office for `radiosity bench`.

A closed room with a window wall (emissive window panels set into it, coplanar, no
overlap), rows of desks with a privacy partition behind each, and ceiling point lights.
The OBJ stays small (a few hundred quads): the element count (>= 50k at the scene file's
default settings) comes from subdivision. Standard library only; the output is
deterministic, so rerunning it reproduces the committed files byte for byte.

    python3 scripts/make-office.py [OUTPUT_DIR]   (default: data/office next to this script)
"""
import os
import sys

W, D, H = 24.0, 16.0, 3.0            # room: x in [0, W], z in [0, D], y up in [0, H], metres
SILL, HEAD = 0.9, 2.5                # window band on the wall z = 0
N_WINDOWS, WINDOW_W = 8, 1.8
DESK_ROWS_Z = [3.0, 6.5, 10.0, 13.5]  # front edge of each row of desks
DESKS_PER_ROW, DESK_PITCH, DESK_X0 = 6, 3.6, 2.0
DESK_W, DESK_D, DESK_H, TOP_T = 1.6, 0.8, 0.75, 0.03
LEG_T = 0.03
PART_T, PART_H = 0.04, 1.4           # partition behind each desk
# Pendant lights 0.8 m below the ceiling: a point light close to a surface makes a
# 1/r^3 hot spot there that no uniform mesh resolves (it dominated every error metric).
LIGHTS_X, LIGHTS_Z, LIGHT_Y, LIGHT_W = [4.0, 12.0, 20.0], [5.0, 11.0], 2.2, 40.0


class Obj:
    def __init__(self):
        self.v = []
        self.lines = []

    def group(self, name, material):
        self.lines.append("o %s" % name)
        self.lines.append("usemtl %s" % material)

    def quad(self, *corners):
        """A face, corners counter-clockwise seen from the lit side."""
        idx = []
        for c in corners:
            self.v.append(c)
            idx.append(len(self.v))
        self.lines.append("f " + " ".join(str(i) for i in idx))

    def box(self, x0, x1, y0, y1, z0, z1, skip_bottom=False):
        """Six outward-facing quads; the bottom is left out when it rests on the floor."""
        self.quad((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0))          # top, +y
        if not skip_bottom:
            self.quad((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))      # bottom, -y
        self.quad((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0))          # -z
        self.quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))          # +z
        self.quad((x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0))          # -x
        self.quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1))          # +x

    def text(self, header):
        out = [header]
        out += ["v %.4f %.4f %.4f" % c for c in self.v]
        out += self.lines
        return "\n".join(out) + "\n"


def wall_z0(o, x0, x1, y0, y1):
    """A piece of the window wall z = 0, facing +z into the room."""
    o.quad((x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0))


def build():
    o = Obj()
    # The room, faces pointing inwards.
    o.group("floor", "carpet")
    o.quad((0, 0, 0), (0, 0, D), (W, 0, D), (W, 0, 0))
    o.group("ceiling", "ceiling")
    o.quad((0, H, 0), (W, H, 0), (W, H, D), (0, H, D))
    o.group("back_wall", "wall")
    o.quad((0, 0, D), (0, H, D), (W, H, D), (W, 0, D))
    o.group("left_wall", "wall")
    o.quad((0, 0, 0), (0, H, 0), (0, H, D), (0, 0, D))
    o.group("right_wall", "wall")
    o.quad((W, 0, 0), (W, 0, D), (W, H, D), (W, H, 0))
    # Window wall: sill and header strips, piers between the windows, windows in the gaps.
    pier = (W - N_WINDOWS * WINDOW_W) / (N_WINDOWS + 1)
    o.group("window_wall", "wall")
    wall_z0(o, 0, W, 0, SILL)
    wall_z0(o, 0, W, HEAD, H)
    for i in range(N_WINDOWS + 1):
        x = i * (pier + WINDOW_W)
        wall_z0(o, x, x + pier, SILL, HEAD)
    o.group("windows", "window")
    for i in range(N_WINDOWS):
        x = pier + i * (pier + WINDOW_W)
        wall_z0(o, x, x + WINDOW_W, SILL, HEAD)
    # Desks (a top on two side panels) with a partition behind each.
    for r, z in enumerate(DESK_ROWS_Z):
        for i in range(DESKS_PER_ROW):
            x = DESK_X0 + i * DESK_PITCH
            o.group("desk_%d_%d" % (r, i), "desk")
            o.box(x, x + DESK_W, DESK_H - TOP_T, DESK_H, z, z + DESK_D)
            for lx in (x + 0.05, x + DESK_W - 0.05 - LEG_T):
                o.box(lx, lx + LEG_T, 0.0, DESK_H - TOP_T, z + 0.05, z + DESK_D - 0.05, skip_bottom=True)
            o.group("partition_%d_%d" % (r, i), "partition")
            pz = z + DESK_D + 0.05
            o.box(x, x + DESK_W, 0.0, PART_H, pz, pz + PART_T, skip_bottom=True)
    return o


MTL = """# Office materials (linear RGB reflectance; the window's Ke is sky radiance, relative units)
newmtl carpet
Kd 0.25 0.25 0.28
newmtl ceiling
Kd 0.8 0.8 0.8
newmtl wall
Kd 0.65 0.63 0.6
newmtl desk
Kd 0.55 0.42 0.3
newmtl partition
Kd 0.3 0.4 0.55
newmtl window
Kd 0.1 0.1 0.1
Ke 3 3.3 3.8
"""


def toml():
    lights = []
    for x in LIGHTS_X:
        for z in LIGHTS_Z:
            lights.append("[[light]]\nposition = [%.1f, %.1f, %.1f]\npower_W = %.1f\ncolor = [1.0, 0.95, 0.85]\n"
                          % (x, LIGHT_Y, z, LIGHT_W))
    return ("# Procedural open-plan office, written by scripts/make-office.py (do not edit by hand).\n"
            "unit = \"m\"\n\n[[mesh]]\nfile = \"office.obj\"\n\n" + "\n".join(lights) +
            "\n[[camera]]\nname = \"entrance\"\neye = [%.1f, 1.6, %.1f]\nlook_at = [%.1f, 1.0, 0.0]\nfov_deg = 60.0\n\n"
            % (W / 2, D - 0.5, W / 2) +
            "# Default meshing: >= 50k elements (the issue's large scene).\n"
            "[meshing]\npatch_size = 2.0\nelement_size = 0.15\n\n"
            "[solver]\ntolerance = 1e-3\nvisibility_rays = 16\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                             "..", "data", "office")
    os.makedirs(out, exist_ok=True)
    o = build()
    with open(os.path.join(out, "office.obj"), "w") as f:
        f.write(o.text("# Procedural office, written by scripts/make-office.py\nmtllib office.mtl"))
    with open(os.path.join(out, "office.mtl"), "w") as f:
        f.write(MTL)
    with open(os.path.join(out, "office.toml"), "w") as f:
        f.write(toml())


if __name__ == "__main__":
    main()
