"""Load times of the CommonRoad and Bench-MR SVG readers, against their libraries alone.

One command.  For each file, the median of ``--repeats`` reads (after one untimed read that
pays for imports):

- CommonRoad: ``nhplan.load_world`` (safe lxml screen, commonroad-io, mapping to a World)
  against commonroad-io's ``CommonRoadFileReader(path).open()`` alone, on the shipped tutorial
  scenario and on a larger copy made here (its dynamic obstacle repeated, about 6 MB);
- Bench-MR SVG: ``nhplan.load_world`` against ``svgelements.SVG.parse`` of the same file (the
  library's own whole-document reader), on every shipped world;
- hostile files: how long the refusal of a "billion laughs" document, an external entity and a
  file one byte over ``max_xml_bytes`` takes.

``ratio`` is nhplan's time over the baseline's (above 1: nhplan is slower).  The last line of
stdout is one JSON object with every figure.

Run: ``.venv/bin/python benchmarks/readers.py [--repeats 5]``
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "data" / "scenarios" / "commonroad" / "ZAM_Tutorial-1_2_T-1.xml"
SVGS = sorted((ROOT / "data" / "scenarios" / "bench-mr" / "polygon_mazes_master").glob("*.svg"))


def _median(fn: Callable[[], object], repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _big_copy(folder: Path, copies: int) -> Path:
    from lxml import etree

    root = etree.parse(str(TUTORIAL)).getroot()
    dyn = root.find("dynamicObstacle")
    anchor = root.find("planningProblem")
    for i in range(copies):
        d = copy.deepcopy(dyn)
        d.set("id", str(10_000 + i))
        anchor.addprevious(d)
    p = folder / "ZAM_Tutorial-big.xml"
    p.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8"))
    return p


def _refusal(path: Path) -> dict[str, Any]:
    import nhplan

    t = time.perf_counter()
    try:
        nhplan.load_world(path)
        message = "accepted"
    except nhplan.InputError as err:
        message = str(err).split(": ", 1)[-1][:90]
    return {"seconds": time.perf_counter() - t, "message": message}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    import svgelements
    from commonroad.common.file_reader import CommonRoadFileReader

    import nhplan

    out: dict[str, Any] = {"benchmark": "readers", "repeats": args.repeats,
                           "load_average": os.getloadavg()[0], "commonroad": [], "svg": []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for path in (TUTORIAL, _big_copy(folder, 300)):
            ours = _median(lambda p=path: nhplan.load_world(p), args.repeats)
            base = _median(lambda p=path: CommonRoadFileReader(str(p)).open(), args.repeats)
            row = {"file": path.name, "mb": path.stat().st_size / 1e6, "nhplan_s": ours,
                   "commonroad_io_s": base, "ratio": ours / base}
            out["commonroad"].append(row)
            print(f"{path.name:28} {row['mb']:6.2f} MB  nhplan {ours * 1e3:8.1f} ms  "
                  f"commonroad-io {base * 1e3:8.1f} ms  ratio {row['ratio']:.2f}")
        for path in SVGS:
            ours = _median(lambda p=path: nhplan.load_world(p), args.repeats)
            base = _median(lambda p=path: list(svgelements.SVG.parse(str(p)).elements()),
                           args.repeats)
            world = nhplan.load_world(path)
            row = {"file": path.name, "obstacles": len(world.obstacles), "nhplan_s": ours,
                   "svgelements_s": base, "ratio": ours / base}
            out["svg"].append(row)
            print(f"{path.name:28} {len(world.obstacles):4d} paths  nhplan {ours * 1e3:7.1f} ms  "
                  f"svgelements {base * 1e3:7.1f} ms  ratio {row['ratio']:.2f}")
        laughs = folder / "laughs.xml"
        ents = "".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">'
                       for p, c in zip("abcdefgh", "bcdefghi", strict=True))
        laughs.write_text(f'<?xml version="1.0"?><!DOCTYPE c [<!ENTITY a "lol">{ents}]>'
                          '<commonRoad commonRoadVersion="2020a" benchmarkID="&i;"/>')
        xxe = folder / "xxe.xml"
        xxe.write_bytes(TUTORIAL.read_bytes().replace(
            b"<commonRoad ", b'<!DOCTYPE c [<!ENTITY s SYSTEM "file:///etc/passwd">]><commonRoad ',
            1))
        over = folder / "over.xml"
        limit = nhplan.world.Limits().max_xml_bytes
        over.write_bytes(TUTORIAL.read_bytes() + b" " * (limit + 1 - TUTORIAL.stat().st_size))
        out["refusals"] = {name: _refusal(p) for name, p in
                           (("billion_laughs", laughs), ("external_entity", xxe),
                            ("over_max_xml_bytes", over))}
        for name, r in out["refusals"].items():
            print(f"{name:20} refused in {r['seconds'] * 1e3:7.1f} ms: {r['message']}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
