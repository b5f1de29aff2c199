#!/usr/bin/env python3
# python3 tests/dcc/make_whitewater.py OUTDIR [--vtu]
# Writes a synthetic whitewater sequence into a pbf output folder, in the format pbf writes it
# (docs/dcc.md): OUTDIR/whitewater/<name>.<FFFF>.ply for every frame of OUTDIR/particles (binary
# little-endian PLY: x y z vx vy vz as float, type as uchar (0 spray, 1 foam, 2 bubble), age as
# float, id as uint), and with --vtu OUTDIR/whitewater/<name>.<FFFF>.vtu (ASCII, vertex cells,
# point data velocity, type (UInt8), age, id (UInt32)) and <name>.pvd. Frame 1 has no whitewater
# (element vertex 0); frame f > 1 has 40 (f + 1) points, each near one of the frame's particles:
# spray two spacings above it, foam half a spacing above, bubbles at the particle. Types, ages and
# ids follow from the point's number, so a check can recompute nothing and read the PLY instead.
# Plain Python (struct), no numpy: it runs where the DCC tools' own Pythons are not at hand.
import os
import re
import struct
import sys


def scene_values(folder):
    with open(os.path.join(folder, "scene.yaml"), encoding="utf-8") as f:
        text = f.read()
    name = re.search(r"^name:\s*(\S+)", text, re.M).group(1)
    fps = float(re.search(r"^\s+fps:\s*([-+0-9.eE]+)", text, re.M).group(1))
    spacing = float(re.search(r"^\s+particle_spacing:\s*([-+0-9.eE]+)", text, re.M).group(1))
    return name, fps, spacing


def particle_positions(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    count = int(re.search(rb"element vertex (\d+)", data[:end]).group(1))
    return [struct.unpack_from("<3f", data, end + 32 * i) for i in range(count)]


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def whitewater_points(frame, positions, spacing):
    """[(x, y, z, vx, vy, vz, type, age, id)] of one frame, values exactly float32."""
    count = 0 if frame == 1 else min(40 * (frame + 1), 3 * len(positions))
    points = []
    for i in range(count):
        kind = (i * 7 + frame) % 3
        x, y, z = positions[(i * 37) % len(positions)]
        lift = (2.0, 0.5, 0.0)[kind] * spacing
        velocity = (0.5 + 0.01 * i, 1.0 - 0.02 * kind, -0.25)
        points.append(tuple(f32(c) for c in (x, y + lift, z) + velocity) +
                      (kind, f32(0.05 * (i % 11) + 0.01 * frame), 1000 * frame + i))
    return points


def write_ply(path, frame, time, points):
    header = ("ply\nformat binary_little_endian 1.0\ncomment pbf whitewater\ncomment frame %d\n"
              "comment time %r\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
              "property float vx\nproperty float vy\nproperty float vz\nproperty uchar type\n"
              "property float age\nproperty uint id\nend_header\n" % (frame, time, len(points)))
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        for p in points:
            f.write(struct.pack("<6fBfI", *p))


def write_vtu(path, time, points):
    def numbers(values, fmt="%.9g"):
        return " ".join(fmt % v for v in values)
    n = len(points)
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        '  <UnstructuredGrid>',
        '    <FieldData>',
        '      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">%r</DataArray>' % time,
        '    </FieldData>',
        '    <Piece NumberOfPoints="%d" NumberOfCells="%d">' % (n, n),
        '      <PointData>',
        '        <DataArray type="Float32" Name="velocity" NumberOfComponents="3" format="ascii">%s</DataArray>'
        % numbers([c for p in points for c in p[3:6]]),
        '        <DataArray type="UInt8" Name="type" format="ascii">%s</DataArray>' % numbers([p[6] for p in points], "%d"),
        '        <DataArray type="Float32" Name="age" format="ascii">%s</DataArray>' % numbers([p[7] for p in points]),
        '        <DataArray type="UInt32" Name="id" format="ascii">%s</DataArray>' % numbers([p[8] for p in points], "%d"),
        '      </PointData>',
        '      <Points>',
        '        <DataArray type="Float32" Name="Points" NumberOfComponents="3" format="ascii">%s</DataArray>'
        % numbers([c for p in points for c in p[0:3]]),
        '      </Points>',
        '      <Cells>',
        '        <DataArray type="Int64" Name="connectivity" format="ascii">%s</DataArray>' % numbers(range(n), "%d"),
        '        <DataArray type="Int64" Name="offsets" format="ascii">%s</DataArray>' % numbers(range(1, n + 1), "%d"),
        '        <DataArray type="UInt8" Name="types" format="ascii">%s</DataArray>' % numbers([1] * n, "%d"),
        '      </Cells>',
        '    </Piece>',
        '  </UnstructuredGrid>',
        '</VTKFile>',
    ]
    with open(path, "w", encoding="ascii") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    folder, vtu = argv[0], "--vtu" in argv[1:]
    name, fps, spacing = scene_values(folder)
    pattern = re.compile(re.escape(name) + r"\.(\d{4,})\.ply$")
    frames = sorted(int(m.group(1)) for m in map(pattern.match, os.listdir(os.path.join(folder, "particles"))) if m)
    out = os.path.join(folder, "whitewater")
    os.makedirs(out, exist_ok=True)
    collection = []
    for f in frames:
        positions = particle_positions(os.path.join(folder, "particles", "%s.%04d.ply" % (name, f)))
        points = whitewater_points(f, positions, spacing)
        write_ply(os.path.join(out, "%s.%04d.ply" % (name, f)), f, f / fps, points)
        if vtu:
            write_vtu(os.path.join(out, "%s.%04d.vtu" % (name, f)), f / fps, points)
            collection.append('    <DataSet timestep="%r" group="" part="0" file="%s.%04d.vtu"/>' % (f / fps, name, f))
    if vtu:
        with open(os.path.join(out, name + ".pvd"), "w", encoding="ascii") as pvd:
            pvd.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                      '  <Collection>\n%s\n  </Collection>\n</VTKFile>\n' % "\n".join(collection))
    print("whitewater: %d frames in %s%s" % (len(frames), out, " (PLY, VTU, PVD)" if vtu else " (PLY)"))


if __name__ == "__main__":
    main(sys.argv[1:])
