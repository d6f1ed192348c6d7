"""Reads a size run (`regrade sizes --out DIR`) back with an independent reader, ezdxf, and
checks it against the graded garments' own TEXCOORD_0 (read here from the GLB files):

- the DXF is sound (ezdxf's audit finds no error), release 12, with the AAMA layers;
- one block per piece and size, each inserted once, with its Piece Name, Size and Quantity;
- each block's sew line (layer 14) and turn/curve points (2, 3) lie on that size's graded
  TEXCOORD_0 within 0.1 mm, its cut line (1) outside the sew line by the seam allowance;
- each notch (layer 4): point + depth * (cos, sin)(angle) is a sew-line point within 0.1 mm;
- the .RUL: the base size's points carry rule numbers (layer 5), and base point + rule growth
  gives every other size's point, with the sizes placed as the nest inserts them, within
  0.05 mm (the table's 0.01 mm rounding and the DXF's 0.001 mm).

Usage: python check_size_run.py DIR. Prints the worst distances; exits 1 on a failed check.
"""

import json
import math
import re
import struct
import sys
from pathlib import Path

import ezdxf
import numpy as np

AAMA_LAYERS = {"1", "2", "3", "4", "5", "7", "14", "15"}
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


def glb_texcoords(path):
    """Every TEXCOORD_0 of every mesh primitive of a GLB, as an (n, 2) array."""
    data = Path(path).read_bytes()
    assert data[:4] == b"glTF", f"{path} is not a GLB"
    json_length = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20 : 20 + json_length])
    bin_start = 20 + json_length + 8
    chunks = []
    for mesh in gltf["meshes"]:
        for primitive in mesh["primitives"]:
            index = primitive["attributes"].get("TEXCOORD_0")
            if index is None:
                continue
            accessor = gltf["accessors"][index]
            assert accessor["componentType"] == 5126 and accessor["type"] == "VEC2", "float VEC2 texture coordinates"
            view = gltf["bufferViews"][accessor["bufferView"]]
            stride = view.get("byteStride", 8)
            start = bin_start + view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
            raw = np.frombuffer(data, dtype=np.uint8, count=stride * (accessor["count"] - 1) + 8, offset=start)
            rows = np.lib.stride_tricks.as_strided(raw, shape=(accessor["count"], 8), strides=(stride, 1))
            chunks.append(rows.copy().view("<f4").reshape(-1, 2).astype(np.float64))
    return np.concatenate(chunks)


def nearest(points, cloud):
    """Distance from each point to the nearest point of the cloud."""
    return np.sqrt(((points[:, None, :] - cloud[None, :, :]) ** 2).sum(axis=2)).min(axis=1)


def main(directory):
    directory = Path(directory)
    sizes = json.loads((directory / "sizes.json").read_text())
    names = [s["name"] for s in sizes["sizes"]]
    base = sizes["base"]
    to_mm = 1000.0 / sizes["file_uv_per_metre"]
    allowance = sizes["seam_allowance_mm"]
    uv = {}
    for s in sizes["sizes"]:
        glb = directory / s["glb"] if s["glb"] else Path(sizes["source_garment"])
        uv[s["name"]] = glb_texcoords(glb) * to_mm

    doc = ezdxf.readfile(directory / sizes["dxf"])
    auditor = doc.audit()
    check(not auditor.has_errors, f"ezdxf audit: {[str(e.message) for e in auditor.errors]}")
    check(doc.dxfversion == "AC1009", f"DXF release {doc.dxfversion}, not R12")

    inserts = {}
    for insert in doc.modelspace().query("INSERT"):
        check(insert.dxf.name not in inserts, f"block {insert.dxf.name} inserted twice")
        inserts[insert.dxf.name] = np.array([insert.dxf.insert.x, insert.dxf.insert.y])

    # The rule table.
    rul = (directory / sizes["rul"]).read_text()
    size_list = re.search(r"^SIZE LIST:\s*(.*)$", rul, re.M).group(1).split()
    check(size_list == names, f"the rule table's sizes {size_list} are not {names}")
    check(re.search(r"^SAMPLE SIZE:\s*(\S+)", rul, re.M).group(1) == base, "sample size")
    rules = {}
    for number, body in re.findall(r"^RULE: DELTA (\d+)\n(.*?)(?=^RULE:|^END)", rul, re.M | re.S):
        values = [float(v) for v in re.split(r"[,\s]+", body.strip())]
        rules[int(number)] = np.array(values).reshape(-1, 2)
        check(len(rules[int(number)]) == len(names), f"rule {number} has {len(rules[int(number)])} sizes")

    pieces = {}
    worst = {"sew": 0.0, "notch": 0.0, "rule": 0.0, "cut": 0.0}
    layers_used = set()
    for block in doc.blocks:
        if block.name.startswith("*"):
            continue
        texts = {}
        for text in block.query("TEXT"):
            layers_used.add(text.dxf.layer)
            key, _, value = text.dxf.text.partition(":")
            texts[key.strip()] = value.strip()
        size = texts.get("Size")
        if not check(size in names and "Piece Name" in texts and "Quantity" in texts, f"{block.name}: piece texts {texts}"):
            continue
        check(block.name in inserts, f"{block.name} is not inserted")
        by_layer = {}
        for entity in block:
            layers_used.add(entity.dxf.layer)
            by_layer.setdefault((entity.dxftype(), entity.dxf.layer), []).append(entity)
        sew_lines = by_layer.get(("POLYLINE", "14"), [])
        cut_lines = by_layer.get(("POLYLINE", "1"), [])
        if not check(len(sew_lines) == 1 and sew_lines[0].is_closed, f"{block.name}: one closed sew line"):
            continue
        sew = np.array([[p[0], p[1]] for p in sew_lines[0].points()])
        d = nearest(sew, uv[size])
        worst["sew"] = max(worst["sew"], d.max())
        check(d.max() <= 0.1, f"{block.name}: sew line {d.max():.3f} mm from the graded TEXCOORD_0")
        points = np.array([[e.dxf.location.x, e.dxf.location.y] for layer in ("2", "3") for e in by_layer.get(("POINT", layer), [])])
        check(len(points) == len(sew) and nearest(points, sew).max() <= 1e-3, f"{block.name}: a turn or curve point on every sew-line point")
        check(len(by_layer.get(("LINE", "7"), [])) == 1, f"{block.name}: a grain line")
        if allowance > 0 and check(len(cut_lines) == 1 and cut_lines[0].is_closed, f"{block.name}: one closed cut line"):
            cut = np.array([[p[0], p[1]] for p in cut_lines[0].points()])
            gap = nearest(cut, sew).min()
            worst["cut"] = max(worst["cut"], abs(gap - allowance))
            check(gap >= allowance * 0.5, f"{block.name}: cut line {gap:.2f} mm from the sew line")
        for notch in by_layer.get(("POINT", "4"), []):
            at = notch.dxf.location
            angle = math.radians(notch.dxf.angle)
            marked = np.array([[at.x + at.z * math.cos(angle), at.y + at.z * math.sin(angle)]])
            miss = nearest(marked, uv[size])[0]
            worst["notch"] = max(worst["notch"], nearest(marked, sew)[0])
            check(nearest(marked, sew)[0] <= 0.1 and miss <= 0.1, f"{block.name}: a notch marks no sew-line point ({nearest(marked, sew)[0]:.3f} mm)")
        check(len(by_layer.get(("POINT", "4"), [])) >= 1, f"{block.name}: notches")
        numbers = None
        if size == base:
            numbered = [(np.array([t.dxf.insert.x, t.dxf.insert.y]), int(t.dxf.text[1:].strip())) for t in block.query("TEXT") if t.dxf.layer == "5" and t.dxf.text.startswith("#")]
            numbers = []
            for p in sew:
                at = [n for q, n in numbered if np.abs(q - p).max() <= 1e-3]
                check(len(at) == 1, f"{block.name}: a rule number on every sew-line point")
                numbers.append(at[0] if at else None)
        pieces.setdefault(texts["Piece Name"], {})[size] = (block.name, sew, numbers)

    check(AAMA_LAYERS <= layers_used, f"layers used {sorted(layers_used)} lack {sorted(AAMA_LAYERS - layers_used)}")
    for piece, by_size in pieces.items():
        if not check(set(by_size) == set(names), f"{piece}: sizes {sorted(by_size)}"):
            continue
        base_block, base_sew, numbers = by_size[base]
        for k, name in enumerate(names):
            block, sew, _ = by_size[name]
            check(len(sew) == len(base_sew), f"{block}: {len(sew)} points, the base has {len(base_sew)}")
            for i, p in enumerate(base_sew):
                if numbers[i] is None or numbers[i] not in rules:
                    check(False, f"{base_block}: point {i} has no rule")
                    continue
                graded = inserts[base_block] + p + rules[numbers[i]][k]
                miss = np.abs(graded - (inserts[block] + sew[i])).max()
                worst["rule"] = max(worst["rule"], miss)
                check(miss <= 0.05, f"{block}: point {i} is {miss:.3f} mm from the base plus its rule")

    print(
        f"{len(pieces)} pieces x {len(names)} sizes; worst: sew line {worst['sew']:.4f} mm from TEXCOORD_0, "
        f"notch {worst['notch']:.4f} mm, base + rule {worst['rule']:.4f} mm, cut line gap off the allowance by {worst['cut']:.2f} mm"
    )
    for failure in failures[:20]:
        print("FAILED:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
