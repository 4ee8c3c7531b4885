"""Frame datasets for the detectors: COCO JSON written by the simulator, read into memory.

The simulator (``pymodel.sim.dataset.export_dataset``) writes ``images/NNNNNN.png`` and
``annotations.json`` (category 1 "drone", ``bbox`` ``[x, y, w, h]`` in pixels; frames without the
prey have no annotation). ``read_coco`` validates it and returns boxes as ``(cx, cy, w, h)``;
``load_frames`` decodes and downscales the images once to a network input size (the same area
filter as ``Detector``), so training and evaluation see exactly what inference sees.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from pymodel.errors import InputError

DRONE_CATEGORY = 1
MANIFEST = "cnn_manifest.json"


@dataclass
class CocoSet:
    """A validated frame set: image paths, their size, and per-image drone boxes ``(k, 4)`` cxcywh."""

    root: Path
    files: list[Path]
    width: int
    height: int
    boxes: list[np.ndarray]
    dropped: dict[str, int] = field(default_factory=dict)  # annotations not used, by reason

    def __len__(self) -> int:
        return len(self.files)


def _req(obj: Any, key: str, typ: type | tuple[type, ...], source: str, where: str) -> Any:
    if not isinstance(obj, dict) or key not in obj:
        raise InputError(source, where, f"missing field {key!r}")
    val = obj[key]
    if not isinstance(val, typ) or isinstance(val, bool):
        raise InputError(source, f"{where}.{key}", f"expected {typ}, got {type(val).__name__}")
    return val


def read_coco(root: str | os.PathLike) -> CocoSet:
    """Read and validate ``root/annotations.json``. All images must share one size.

    Drone boxes are clipped to the frame; boxes of zero area after clipping and annotations of other
    categories are dropped and counted in ``CocoSet.dropped`` (never silently).
    """
    root = Path(root)
    src = root / "annotations.json"
    try:
        doc = json.loads(src.read_text())
    except FileNotFoundError:
        raise InputError(str(src), "", "not found (generate the set with `python -m pymodel scene export`)") from None
    except json.JSONDecodeError as exc:
        raise InputError(str(src), f"line {exc.lineno}", f"invalid JSON: {exc.msg}") from None
    images = _req(doc, "images", list, str(src), "")
    anns = _req(doc, "annotations", list, str(src), "")
    cats = doc.get("categories", [])
    if cats and not any(isinstance(c, dict) and c.get("id") == DRONE_CATEGORY for c in cats):
        raise InputError(str(src), "categories", f"no category with id {DRONE_CATEGORY} (drone)")
    index: dict[int, int] = {}
    files: list[Path] = []
    sizes = set()
    for k, im in enumerate(images):
        where = f"images[{k}]"
        iid = _req(im, "id", int, str(src), where)
        name = _req(im, "file_name", str, str(src), where)
        w = _req(im, "width", int, str(src), where)
        h = _req(im, "height", int, str(src), where)
        if iid in index:
            raise InputError(str(src), f"{where}.id", f"duplicate image id {iid}")
        index[iid] = k
        path = root / name
        if not path.exists() and (root / "images" / name).exists():
            path = root / "images" / name  # COCO file_name relative to the images folder
        files.append(path)
        sizes.add((w, h))
    if len(sizes) > 1:
        raise InputError(str(src), "images", f"images of several sizes {sorted(sizes)}; one size expected")
    if not images:
        raise InputError(str(src), "images", "empty: no frames")
    width, height = sizes.pop()
    per_image: list[list[tuple[float, float, float, float]]] = [[] for _ in images]
    dropped = {"other_category": 0, "empty_after_clip": 0, "clipped": 0}
    for k, a in enumerate(anns):
        where = f"annotations[{k}]"
        iid = _req(a, "image_id", int, str(src), where)
        if iid not in index:
            raise InputError(str(src), f"{where}.image_id", f"unknown image id {iid}")
        if a.get("category_id", DRONE_CATEGORY) != DRONE_CATEGORY:
            dropped["other_category"] += 1
            continue
        bbox = _req(a, "bbox", list, str(src), where)
        if len(bbox) != 4 or not all(isinstance(v, int | float) and np.isfinite(v) for v in bbox):
            raise InputError(str(src), f"{where}.bbox", f"expected 4 finite numbers [x, y, w, h], got {bbox}")
        x0, y0, bw, bh = (float(v) for v in bbox)
        if bw < 0 or bh < 0:
            raise InputError(str(src), f"{where}.bbox", f"negative width or height in {bbox}")
        cx0, cy0 = max(x0, 0.0), max(y0, 0.0)
        cx1, cy1 = min(x0 + bw, float(width)), min(y0 + bh, float(height))
        if cx1 - cx0 <= 0 or cy1 - cy0 <= 0:
            dropped["empty_after_clip"] += 1
            continue
        if (cx0, cy0, cx1, cy1) != (x0, y0, x0 + bw, y0 + bh):
            dropped["clipped"] += 1  # kept, but counted: part of the box was outside the frame
        per_image[index[iid]].append(((cx0 + cx1) / 2, (cy0 + cy1) / 2, cx1 - cx0, cy1 - cy0))
    boxes = [np.asarray(b, np.float64).reshape(-1, 4) for b in per_image]
    return CocoSet(root, files, width, height, boxes, dropped)


def load_frames(ds: CocoSet, input_hw: tuple[int, int] | None = None, progress: bool = False) -> np.ndarray:
    """Decode every image as RGB uint8, downscaled with the area filter to ``input_hw`` if given."""
    from tqdm import tqdm

    h, w = input_hw if input_hw is not None else (ds.height, ds.width)
    out = np.empty((len(ds), h, w, 3), np.uint8)
    it = tqdm(ds.files, desc=f"read {ds.root.name}", unit="img", disable=not progress, leave=False)
    for k, f in enumerate(it):
        bgr = cv2.imread(str(f), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(str(f), "", "cannot be read as an image")
        if bgr.shape[:2] != (ds.height, ds.width):
            raise InputError(str(f), "size", f"{bgr.shape[1]} x {bgr.shape[0]}, annotations say "
                                             f"{ds.width} x {ds.height}")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        out[k] = rgb if (h, w) == rgb.shape[:2] else cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    return out


def scale_boxes(boxes: list[np.ndarray], sx: float, sy: float) -> list[np.ndarray]:
    """Scale ``(cx, cy, w, h)`` boxes by ``sx`` horizontally and ``sy`` vertically."""
    s = np.array([sx, sy, sx, sy])
    return [b * s for b in boxes]


def ensure_generated(out_dir: str | os.PathLike, n_frames: int, seed: int, width: int = 640, height: int = 480,
                     scenarios: Any = None, progress: bool = True) -> Path:
    """Generate a set with the simulator unless ``out_dir`` already holds one of the same parameters.

    A manifest records the parameters; a set is (re)generated into a temporary folder and renamed, so
    an interrupted run never leaves a half-written set that looks complete.
    """
    import shutil

    from pymodel.sim.dataset import export_dataset

    out = Path(out_dir)
    params = {"n_frames": n_frames, "seed": seed, "width": width, "height": height,
              "scenarios": scenarios if scenarios is None or isinstance(scenarios, str) else list(scenarios)}
    man = out / MANIFEST
    if man.is_file() and (out / "annotations.json").is_file():
        try:
            if json.loads(man.read_text()) == params:
                return out
        except json.JSONDecodeError:
            pass
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    kwargs = {} if scenarios is None else {"scenarios": scenarios}
    export_dataset(tmp, n_frames=n_frames, seed=seed, width=width, height=height, progress=progress, **kwargs)
    (tmp / MANIFEST).write_text(json.dumps(params, indent=1))
    shutil.rmtree(out, ignore_errors=True)
    os.replace(tmp, out)
    return out
