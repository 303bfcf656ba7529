#!/usr/bin/env python3
"""Trims real FDS cases (MIT-licensed sources only) into the small fixtures of this folder.

Usage: python3 trim.py [FDS_REAL]  (writes room_fire_2mesh, stretched_2mesh, hfg_2mesh beside
this script). FDS_REAL defaults to the shared data beside the repository,
<repository>/../shared/data/fds_real, found from this script's own location. Keeps chosen meshes (renumbered 1..n in the .smv) and chosen frames of their data
files; the records of every kept frame are copied byte for byte.
"""
import os, struct, sys

HERE = os.path.dirname(os.path.abspath(__file__))
# testdata/fds/ -> repository root -> its sibling shared/data/fds_real.
REPO = os.path.dirname(os.path.dirname(HERE))
SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(REPO), "shared", "data", "fds_real")
if not os.path.isdir(SRC):
    sys.exit(f"trim.py: {SRC} is absent; pass the fds_real folder of the shared data as the argument")


def records(b, off=0):
    out = []
    while off + 4 <= len(b):
        (n,) = struct.unpack_from("<i", b, off)
        out.append((off, off + 8 + n))
        off += 8 + n
    return out


def trim_sf(src, dst, frames):
    b = open(src, "rb").read()
    recs = records(b)
    head = b[: recs[3][1]]
    body = recs[4:]
    out = bytearray(head)
    for f in frames:
        t, d = body[2 * f], body[2 * f + 1]
        out += b[t[0] : d[1]]
    open(dst, "wb").write(out)


def trim_s3d(src, dst, frames):
    b = open(src, "rb").read()
    recs = records(b)
    out = bytearray(b[: recs[0][1]])
    body = recs[1:]
    for f in frames:
        out += b[body[3 * f][0] : body[3 * f + 2][1]]
    open(dst, "wb").write(out)
    sz = open(src + ".sz").read().splitlines()
    open(dst + ".sz", "w").write("\n".join([sz[0]] + [sz[1 + f] for f in frames]) + "\n")


def smv_blocks(text):
    """Splits the .smv into (keyword, lines) blocks at column-1 keywords."""
    lines = text.split("\n")
    blocks, cur = [], None
    for l in lines:
        if l and not l[0].isspace() and l.split()[0].isupper() and not l[0].isdigit() and not l.startswith("-"):
            cur = [l]
            blocks.append(cur)
        elif cur is not None:
            cur.append(l)
    return blocks


def trim_smv(src, dst, keep_meshes, keep_file):
    text = open(src, newline="").read().replace("\r\n", "\n")
    blocks = smv_blocks(text)
    out, mesh, renum = [], 0, {m: i + 1 for i, m in enumerate(keep_meshes)}
    for blk in blocks:
        kw = blk[0].split()[0]
        if kw == "OFFSET":
            mesh += 1
        if kw in ("OFFSET", "GRID", "PDIM", "TRNX", "TRNY", "TRNZ", "OBST", "VENT", "CVENT"):
            if mesh in renum:
                out.append(blk)
            continue
        if kw == "NMESHES":
            out.append([blk[0], "%6d" % len(keep_meshes), ""])
            continue
        if kw in ("SLCF", "SLCC", "SMOKF3D", "SMOKG3D", "XYZ", "BNDF", "PRT5", "PL3D", "DEVICE_ACT",
                  "HIDE_OBST", "SHOW_OBST", "OPEN_VENT", "CLOSE_VENT", "ISOG", "BNDS", "SLCT"):
            if kw in ("XYZ", "DEVICE_ACT"):
                continue
            m = int(blk[0].split()[1 if kw != "PL3D" else 2])
            if m not in renum or kw not in ("SLCF", "SLCC", "SMOKF3D") or not keep_file(blk[1].strip()):
                continue
            toks = blk[0].split(None, 2)
            first = "%s%6d" % (kw, renum[m])
            rest = blk[0][len(kw) :].lstrip()[len(str(m)) :]
            out.append([first + rest] + blk[1:])
            continue
        out.append(blk)
    open(dst, "w").write("\n".join("\n".join(b) for b in out))


def case(name, src_dir, smv, meshes, files, frames_sf, frames_s3d):
    d = os.path.join(HERE, name)
    os.makedirs(d, exist_ok=True)
    keep = set()
    for f, kind in files:
        s = os.path.join(SRC, src_dir, f)
        # File names keep their original mesh numbers; only the .smv's mesh numbers change.
        keep.add(f)
        if kind == "sf":
            trim_sf(s, os.path.join(d, f), frames_sf)
        else:
            trim_s3d(s, os.path.join(d, f), frames_s3d)
    trim_smv(os.path.join(SRC, src_dir, smv), os.path.join(d, smv), meshes, lambda f: f in keep)


case("room_fire_2mesh", "fdsvismap_room_fire", "model.smv", [1, 5],
     [("model_1_3.sf", "sf"), ("model_5_3.sf", "sf"), ("model_1_1.s3d", "s3d"), ("model_5_1.s3d", "s3d")],
     [100, 125, 150], [100, 125, 150])
case("stretched_2mesh", "pyfdstools_stretched_mesh", "stretched_mesh_example.smv", [1, 9],
     [("stretched_mesh_example_1_1.sf", "sf"), ("stretched_mesh_example_9_1.sf", "sf")], [0, 1, 2], [])
case("hfg_2mesh", "pyfdstools_hfg_slice", "hfg_slice.smv", [1, 2],
     [("hfg_slice_1_1.sf", "sf"), ("hfg_slice_2_1.sf", "sf"), ("hfg_slice_1_1.s3d", "s3d"), ("hfg_slice_2_1.s3d", "s3d")],
     [10, 20, 30], [300, 600, 985])
