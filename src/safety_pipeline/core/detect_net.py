"""The builtin person detector's network: a small fully-convolutional centre-heatmap model.

CenterNet-style (Zhou et al. 2019, "Objects as Points"), cut down for a CPU: a stride-4 feature
map (plain 3x3 convolutions to stride 4, depthwise-separable blocks after) plus a stride-8 context
branch and the stride-2 features (folded into stride 4) added to it, and five output maps at
stride 4: the person-centre logit, the centre's sub-cell offset (x, y, in cells) and the log of the
box width and height (in cells). People seen from 5-30 m are 4-100 px, so one stride-4 cell is at
most about the size of the smallest person.
"""
import copy

import torch
from torch import nn
from torch.nn import functional as F
from torch.nn.utils.fusion import fuse_conv_bn_eval

STRIDE = 4
OUTPUTS = 5  # heat logit, offset x, offset y, log width, log height
HEAT_PRIOR = 0.01


def _conv(cin, cout, stride=1):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


def _separable(channels, dilation=1):
    return nn.Sequential(
        nn.Conv2d(channels, channels, 3, 1, dilation, dilation=dilation, groups=channels, bias=False),
        nn.BatchNorm2d(channels), nn.ReLU(inplace=True),
        nn.Conv2d(channels, channels, 1, bias=False), nn.BatchNorm2d(channels), nn.ReLU(inplace=True))


class CentreNet(nn.Module):
    """(N, 3, H, W) BGR in [0, 1], H and W multiples of 8 -> (N, OUTPUTS, H / 4, W / 4)."""

    def __init__(self, width=24):
        super().__init__()
        self.width = width
        self.down2 = _conv(3, 12, 2)
        self.down4 = nn.Sequential(_conv(12, width, 2), _separable(width))
        # The stride-2 features folded into stride 4 (each cell's 2x2 of them side by side), so the
        # head sees sub-cell detail: a person of 5-10 px spans only 1-3 cells.
        self.unshuffle = nn.PixelUnshuffle(2)
        self.detail = nn.Conv2d(4 * 12, width, 1)
        self.down8 = nn.Sequential(_conv(width, 2 * width, 2), _separable(2 * width),
                                   _separable(2 * width, 2), _separable(2 * width, 4))
        self.lateral = nn.Conv2d(2 * width, width, 1)
        self.head = nn.Sequential(_separable(width), nn.Conv2d(width, OUTPUTS, 1))
        with torch.no_grad():
            self.head[-1].bias.zero_()
            self.head[-1].bias[0] = -torch.log(torch.tensor((1 - HEAT_PRIOR) / HEAT_PRIOR))

    def forward(self, x):
        f2 = self.down2(x - 0.5)
        f4 = self.down4(f2)
        f8 = self.lateral(self.down8(f4))
        context = F.interpolate(f8, scale_factor=2.0, mode="nearest")  # sides multiples of 8: f4 is twice f8
        return self.head(f4 + self.detail(self.unshuffle(f2)) + context)

    def for_inference(self):
        """A copy for inference, the same function up to float rounding: each convolution and its
        batch norm folded into one convolution, the 1x1 convolution of the unshuffled stride-2
        features as one 2x2 convolution of stride 2 on them (onnxruntime runs a pixel_unshuffle as
        a slow 6-D transpose), in eval mode and channels-last memory (about 40 % faster in torch on
        a CPU than the training layout)."""
        model = copy.deepcopy(self).eval()
        for block in model.modules():
            if isinstance(block, nn.Sequential):
                for i in range(len(block) - 1):
                    if isinstance(block[i], nn.Conv2d) and isinstance(block[i + 1], nn.BatchNorm2d):
                        block[i], block[i + 1] = fuse_conv_bn_eval(block[i], block[i + 1]), nn.Identity()
        model.unshuffle, model.detail = nn.Identity(), _strided(model.detail, 2)
        return model.to(memory_format=torch.channels_last)


def _strided(conv, factor):
    """The 1x1 convolution ``conv`` of ``pixel_unshuffle(x, factor)`` as a convolution of ``x``
    with a factor x factor kernel and stride (unshuffled channel c * factor² + i * factor + j is
    pixel (i, j) of channel c's block)."""
    out, channels = conv.out_channels, conv.in_channels // factor ** 2
    strided = nn.Conv2d(channels, out, factor, factor).eval()
    with torch.no_grad():
        strided.weight.copy_(conv.weight.reshape(out, channels, factor, factor))
        strided.bias.copy_(conv.bias)
    return strided
