#!/usr/bin/env python3
"""check_outputs.py DIR: every file a run left in DIR is complete, as a reader would take it.

Run by tests/apps/resume_runs.cmake on the folders of runs killed with SIGKILL (and of whole runs):
  - no output-looking temporary file: a temporary name starts with '.' and ends '.tmp';
  - every particles_NNNNN.ply and surface_NNNNN.ply: its header parses and the body has exactly
    the bytes the header announces; every surface_NNNNN.obj ends with a complete line and its
    faces name existing vertices;
  - every .vtp: the XML before the appended block parses, every DataArray's block holds the
    bytes its type, components and count need, the blocks are contiguous and the file ends with
    the closing tags; with python3-vtk9 installed, vtkXMLPolyDataReader also reads it;
  - particles.pvd / surface.pvd: parse, name only existing files, and their times are
    stats.csv's rows' (the index is written after its files, before stats.csv's row);
  - stats.csv: the header, then complete rows of 18 fields (the last the step's binding bound);
  - checkpoint.bin: its magic and the payload's size as its header says; summary.json parses.
Prints what it checked; exits 1 naming the first file that is not complete.
"""
import json
import os
import re
import struct
import sys
import xml.etree.ElementTree as ET

SIZES = {"Float32": 4, "Float64": 8, "Int32": 4, "UInt32": 4, "Int64": 8, "UInt64": 8, "UInt8": 1}
TAIL = b"\n  </AppendedData>\n</VTKFile>\n"


def fail(path, why):
    print(f"check_outputs: {path}: {why}")
    sys.exit(1)


def ply_header(path, data):
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        fail(path, "no complete PLY header")
    lines = data[:end].decode("ascii").splitlines()
    elements, props = [], {}
    for line in lines:
        w = line.split()
        if w[0] == "element":
            elements.append((w[1], int(w[2])))
            props[w[1]] = []
        elif w[0] == "property":
            props[elements[-1][0]].append(w[1:])
    return end + len("end_header\n"), elements, props


def check_ply(path):
    data = open(path, "rb").read()
    body, elements, props = ply_header(path, data)
    size = 0
    for name, n in elements:
        p = props[name]
        if any(x[0] == "list" for x in p):  # faces: uchar count + 3 ints, as write_mesh_ply
            size += n * 13
        else:
            size += n * 4 * len(p)
    if len(data) - body != size:
        fail(path, f"body of {len(data) - body} bytes, the header announces {size}")
    return dict(elements)


def check_obj(path):
    data = open(path, "rb").read()
    if data and not data.endswith(b"\n"):
        fail(path, "the last line is not complete")
    v = 0
    for line in data.decode("ascii").splitlines():
        if line.startswith("v "):
            v += 1
        elif line.startswith("f "):
            for c in line.split()[1:]:
                if not 1 <= int(c.split("/")[0]) <= v:
                    fail(path, f"a face names vertex {c} of {v}")


def check_vtp(path, vtk):
    data = open(path, "rb").read()
    marker = b'<AppendedData encoding="raw">\n   _'
    at = data.find(marker)
    if at < 0:
        fail(path, "no appended data block")
    root = ET.fromstring(data[:at] + b"</VTKFile>")
    if root.get("type") != "PolyData" or root.get("header_type") != "UInt64":
        fail(path, "not a VTK XML PolyData file with UInt64 headers")
    piece = root.find("PolyData/Piece")
    npts = int(piece.get("NumberOfPoints"))
    cells = {k: int(piece.get("NumberOf" + k)) for k in ("Verts", "Polys")}
    block = data[at + len(marker):]
    offset = 0
    arrays = {}
    for section in piece:
        for da in section.iter("DataArray"):
            comps = int(da.get("NumberOfComponents", "1"))
            if section.tag in ("PointData", "Points"):
                count = npts * comps
            elif da.get("Name") == "offsets":
                count = cells[section.tag]
            else:  # connectivity: verts 1, triangles 3 points each
                count = cells[section.tag] * (1 if section.tag == "Verts" else 3)
            want = count * SIZES[da.get("type")]
            if int(da.get("offset")) != offset:
                fail(path, f"{da.get('Name')} at offset {da.get('offset')}, expected {offset}")
            if len(block) < offset + 8:
                fail(path, f"truncated before {da.get('Name')}")
            (n,) = struct.unpack_from("<Q", block, offset)
            if n != want or len(block) < offset + 8 + n:
                fail(path, f"{da.get('Name')}: {n} bytes announced, {want} needed, {len(block) - offset - 8} there")
            arrays[(section.tag, da.get("Name"))] = (da.get("type"), block[offset + 8 : offset + 8 + n])
            offset += 8 + n
    if block[offset:] != TAIL:
        fail(path, "does not end with the closing tags right after the last array")
    if vtk:
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(path)
        r.Update()
        out = r.GetOutput()
        if r.GetErrorCode() != 0 or out.GetNumberOfPoints() != npts:
            fail(path, f"vtkXMLPolyDataReader: error {r.GetErrorCode()}, {out.GetNumberOfPoints()} points")
    return npts, cells, arrays, float(root.find("PolyData/FieldData/DataArray").text)


def read_stats(path):
    data = open(path, "rb").read().decode("ascii")
    if not data.endswith("\n"):
        fail(path, "the last row is not complete")
    lines = data.splitlines()
    if lines[0] != ("step,time_s,dt_s,kinetic_energy_J,max_speed_m_s,min_x_m,min_y_m,min_z_m,max_x_m,max_y_m,max_z_m,"
                    "min_clearance_m,penetrations,density_error_mean,density_error_max,iterations_divergence,"
                    "iterations_density,dt_bound"):
        fail(path, "not stats.csv's header")
    rows = [l.split(",") for l in lines[1:]]
    bounds = {"-", "fixed", "cfl", "force", "viscous", "tension", "max"}
    for i, r in enumerate(rows):
        if len(r) != 18:
            fail(path, f"row {i} has {len(r)} fields")
        [float(x) for x in r[:17]]
        if r[17] not in bounds:
            fail(path, f"row {i}: dt_bound {r[17]!r} is none of {sorted(bounds)}")
    return rows


def check_pvd(path, stats, vtp_times):
    root = ET.parse(path).getroot()
    if root.get("type") != "Collection":
        fail(path, "not a VTK Collection")
    sets = list(root.iter("DataSet"))
    for i, ds in enumerate(sets):
        f = ds.get("file")
        if f not in vtp_times:
            fail(path, f"names {f}, which is not a complete .vtp here")
        t = float(ds.get("timestep"))
        if stats is not None and (i >= len(stats) or float(stats[i][1]) != t):
            fail(path, f"entry {i} at t = {t}, stats.csv's row {i} says otherwise")
        if vtp_times[f] != t:
            fail(path, f"entry {i} at t = {t}, {f}'s TimeValue is {vtp_times[f]}")
        if not re.fullmatch(r"(particles|surface)_%05d\.vtp" % i, f):
            fail(path, f"entry {i} names {f}")
    return len(sets)


def main():
    d = sys.argv[1]
    try:
        import vtk  # python3-vtk9, when installed

        vtk.vtkObject.GlobalWarningDisplayOff()
    except ImportError:
        vtk = None
    names = sorted(os.listdir(d))
    temps = [n for n in names if n.startswith(".") and n.endswith(".tmp")]
    for n in names:
        if n.endswith(".tmp") and n not in temps:
            fail(os.path.join(d, n), "a temporary file under a name a reader could take for an output")
    vtp_times, counts = {}, {}
    for n in names:
        p = os.path.join(d, n)
        if n in temps:
            continue
        if n.endswith(".ply"):
            check_ply(p)
        elif n.endswith(".obj"):
            check_obj(p)
        elif n.endswith(".vtp"):
            vtp_times[n] = check_vtp(p, vtk)[3]
        counts[os.path.splitext(n)[1]] = counts.get(os.path.splitext(n)[1], 0) + 1
    stats = read_stats(os.path.join(d, "stats.csv")) if "stats.csv" in names else None
    indexed = {}
    for kind in ("particles", "surface"):
        if kind + ".pvd" in names:
            indexed[kind] = check_pvd(os.path.join(d, kind + ".pvd"), stats, vtp_times)
    if "checkpoint.bin" in names:
        data = open(os.path.join(d, "checkpoint.bin"), "rb").read()
        if data[:8] != b"FLUIDCKP" or len(data) < 28 or struct.unpack_from("<Q", data, 12)[0] != len(data) - 28:
            fail(os.path.join(d, "checkpoint.bin"), "not a complete checkpoint")
    if "summary.json" in names:
        json.load(open(os.path.join(d, "summary.json")))
    print(
        f"check_outputs: {d}: complete: {counts}, stats.csv rows {len(stats) if stats else 0}, "
        f"indexed {indexed}, hidden temporary files {temps}, vtk reader {'yes' if vtk else 'not installed'}"
    )


if __name__ == "__main__":
    main()
