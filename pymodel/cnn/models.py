"""The three detector networks, in plain ``torch.nn`` (torchvision does not work with the pinned torch).

The paper's design space pairs a feature extractor (SqueezeNet, GoogLeNet, ResNet50) with a detector
head (YOLO, Faster R-CNN). We keep the three backbone families and make every variant a single-shot,
anchor-free detector of one class on a stride-8 grid (a YOLO-style grid, with CenterNet-style
targets), because a two-stage Faster R-CNN cannot be trained from scratch within our CPU budget.
They span accuracy against latency the way the paper's families do:

- ``squeezenet_yolo``: SqueezeNet fire modules (1x1 squeeze, 1x1 + 3x3 expand), one 1x1 head. Fastest.
- ``googlenet_yolo``: GoogLeNet inception modules (1x1, 3x3, double-3x3 and pool branches), a 3x3 head.
- ``resnet_retina``: ResNet basic blocks, with a RetinaNet-style heavy head (separate score and box
  towers of two 3x3 convolutions each); RetinaNet-ResNet50 is what the authors' code ran.

Every network maps a normalised image ``(N, 3, H, W)`` (H, W multiples of 16) to a raw head map
``(N, 5, H/8, W/8)``: channel 0 the objectness logit, 1-2 the centre offset from the cell (logits
of a sigmoid), 3-4 the log box width and height in units of the stride. Decoding is in ``boxes.py``.
Backbones reach stride 16 for context and merge back into stride 8 (an FPN-like top-down add) so
that small far drones keep their resolution.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import nn

STRIDE = 8
HEAD_CHANNELS = 5  # objectness, dx, dy, log w, log h


def conv_bn(cin: int, cout: int, k: int = 3, stride: int = 1, groups: int = 1) -> nn.Sequential:
    """Convolution + batch norm + ReLU, the unit every backbone is built from."""
    return nn.Sequential(
        nn.Conv2d(cin, cout, k, stride, k // 2, groups=groups, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class Fire(nn.Module):
    """SqueezeNet fire module: squeeze to few channels with 1x1, expand with parallel 1x1 and 3x3."""

    def __init__(self, cin: int, squeeze: int, expand: int):
        super().__init__()
        self.squeeze = conv_bn(cin, squeeze, 1)
        self.e1 = conv_bn(squeeze, expand // 2, 1)
        self.e3 = conv_bn(squeeze, expand - expand // 2, 3)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        s = self.squeeze(x)
        return torch.cat([self.e1(s), self.e3(s)], 1)


class Inception(nn.Module):
    """GoogLeNet inception module (v2 style: the 5x5 branch is two 3x3), branches concatenated."""

    def __init__(self, cin: int, b1: int, b3r: int, b3: int, b5r: int, b5: int, bp: int):
        super().__init__()
        self.b1 = conv_bn(cin, b1, 1)
        self.b3 = nn.Sequential(conv_bn(cin, b3r, 1), conv_bn(b3r, b3, 3))
        self.b5 = nn.Sequential(conv_bn(cin, b5r, 1), conv_bn(b5r, b5, 3), conv_bn(b5, b5, 3))
        self.bp = nn.Sequential(nn.MaxPool2d(3, 1, 1), conv_bn(cin, bp, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.b1(x), self.b3(x), self.b5(x), self.bp(x)], 1)


class BasicBlock(nn.Module):
    """ResNet basic block: two 3x3 convolutions and an identity (or 1x1 projection) shortcut."""

    def __init__(self, cin: int, cout: int, stride: int = 1):
        super().__init__()
        self.c1 = conv_bn(cin, cout, 3, stride)
        self.c2 = nn.Sequential(nn.Conv2d(cout, cout, 3, 1, 1, bias=False), nn.BatchNorm2d(cout))
        self.short: nn.Module = nn.Identity()
        if stride != 1 or cin != cout:
            self.short = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))
        self.relu = nn.ReLU(inplace=True)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.relu(self.c2(self.c1(x)) + self.short(x))


class TopDown(nn.Module):
    """Merge stride-16 context into stride-8 features: 1x1 laterals, nearest 2x upsample, add."""

    def __init__(self, c8: int, c16: int, cout: int):
        super().__init__()
        self.l8 = conv_bn(c8, cout, 1)
        self.l16 = conv_bn(c16, cout, 1)

    def forward(self, f8: torch.Tensor, f16: torch.Tensor) -> torch.Tensor:
        up = nn.functional.interpolate(self.l16(f16), size=f8.shape[-2:], mode="nearest")
        return self.l8(f8) + up


def _init_head_bias(conv: nn.Conv2d, prior: float = 0.01) -> None:
    """Start the objectness at a low prior (RetinaNet trick) so the loss is not swamped at step 0."""
    assert conv.bias is not None
    nn.init.constant_(conv.bias, 0.0)
    nn.init.constant_(conv.bias[0], float(-torch.log(torch.tensor((1 - prior) / prior))))


class SqueezeNetYolo(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.stem = nn.Sequential(conv_bn(3, 24, 3, 2), nn.MaxPool2d(2))  # stride 4
        self.s8 = nn.Sequential(Fire(24, 16, 48), nn.MaxPool2d(2), Fire(48, 16, 64), Fire(64, 16, 64))
        self.s16 = nn.Sequential(nn.MaxPool2d(2), Fire(64, 24, 96), Fire(96, 24, 96))
        self.merge = TopDown(64, 96, 64)
        self.head = nn.Conv2d(64, HEAD_CHANNELS, 1)
        _init_head_bias(self.head)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        f8 = self.s8(self.stem(x))
        return self.head(self.merge(f8, self.s16(f8)))


class GoogLeNetYolo(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.stem = nn.Sequential(conv_bn(3, 32, 3, 2), conv_bn(32, 48, 3, 2))  # stride 4
        self.s8 = nn.Sequential(
            nn.MaxPool2d(3, 2, 1),
            Inception(48, 24, 24, 32, 8, 16, 16),  # -> 88
            Inception(88, 32, 32, 48, 12, 24, 24),  # -> 128
        )
        self.s16 = nn.Sequential(
            nn.MaxPool2d(3, 2, 1),
            Inception(128, 48, 32, 64, 12, 32, 32),  # -> 176
            Inception(176, 64, 48, 80, 16, 32, 32),  # -> 208
        )
        self.merge = TopDown(128, 208, 96)
        self.head = nn.Sequential(conv_bn(96, 96, 3), nn.Conv2d(96, HEAD_CHANNELS, 1))
        _init_head_bias(self.head[-1])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        f8 = self.s8(self.stem(x))
        return self.head(self.merge(f8, self.s16(f8)))


class ResNetRetina(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.stem = conv_bn(3, 24, 3, 2)  # stride 2
        self.s4 = nn.Sequential(BasicBlock(24, 32, 2), BasicBlock(32, 32))
        self.s8 = nn.Sequential(BasicBlock(32, 64, 2), BasicBlock(64, 64))
        self.s16 = nn.Sequential(BasicBlock(64, 128, 2), BasicBlock(128, 128))
        self.merge = TopDown(64, 128, 80)
        self.score_tower = nn.Sequential(conv_bn(80, 80, 3), conv_bn(80, 80, 3), nn.Conv2d(80, 1, 3, 1, 1))
        self.box_tower = nn.Sequential(conv_bn(80, 80, 3), conv_bn(80, 80, 3), nn.Conv2d(80, 4, 3, 1, 1))
        score = self.score_tower[-1]
        assert isinstance(score, nn.Conv2d) and score.bias is not None
        nn.init.constant_(score.bias, float(-torch.log(torch.tensor(99.0))))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        f8 = self.s8(self.s4(self.stem(x)))
        m = self.merge(f8, self.s16(f8))
        return torch.cat([self.score_tower(m), self.box_tower(m)], 1)


@dataclass(frozen=True)
class VariantSpec:
    """A detector variant: its network, the paper family it follows, and its internal input size.

    ``input_hw`` is the size the 640 x 480 frame is downscaled to before inference (a multiple of 16);
    smaller inputs trade far-drone recall for latency.
    """

    name: str
    family: str
    build: Callable[[], nn.Module]
    input_hw: tuple[int, int]


VARIANTS: dict[str, VariantSpec] = {
    v.name: v
    for v in (
        VariantSpec("squeezenet_yolo", "SqueezeNet fire modules + single-shot YOLO-style grid head",
                    SqueezeNetYolo, (192, 256)),
        # the fusion's detector: full frame since 2026-12-21, for the 6-40 px drones
        # (docs/decisions/cnn.md, G640)
        VariantSpec("googlenet_yolo", "GoogLeNet inception modules + single-shot YOLO-style grid head",
                    GoogLeNetYolo, (480, 640)),
        VariantSpec("resnet_retina", "ResNet basic blocks + RetinaNet-style heavy head (two towers)",
                    ResNetRetina, (480, 640)),
    )
}


def build_model(variant: str, reg_radius: int = 0) -> nn.Module:
    """A freshly initialised network of ``variant`` (call ``torch.manual_seed`` first for determinism).

    ``reg_radius`` (kept as the attribute ``reg_radius``, which decoding reads) is how far from a
    box's centre cell the head learns the box (``boxes.py``); it is part of what a checkpoint records.
    """
    if variant not in VARIANTS:
        raise KeyError(f"unknown CNN variant {variant!r}; known: {', '.join(VARIANTS)}")
    if reg_radius not in (0, 1):
        raise ValueError(f"reg_radius must be 0 or 1, got {reg_radius!r}")
    model = VARIANTS[variant].build()
    model.reg_radius = reg_radius
    return model
