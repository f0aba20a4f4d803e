#!/usr/bin/env python3
"""Export the TorchScript models garmentgen loads in-process (docs/MODELS.md).

Run on a machine with internet and PyTorch + Hugging Face transformers (pip install torch
transformers; lpips for the LPIPS export). Not run in CI: garmentgen's tests build tiny models of
the same interfaces in C++.

  # CLIP-family image encoder (vision tower + projection), traced at 224 x 224:
  python3 tools/export_image_encoder.py clip --model patrickjohncyh/fashion-clip --out fashion-clip.pt
  # LPIPS (AlexNet features, the paper's metric):
  python3 tools/export_image_encoder.py lpips --net alex --out lpips-alex.pt

Contracts (what garmentgen checks on load):
  clip:  forward(x) with x N x 3 x 224 x 224 float32, CLIP-normalised RGB ((x - mean) / std with
         mean (0.48145466, 0.4578275, 0.40821073), std (0.26862954, 0.26130258, 0.27577711));
         returns N x D image embeddings (the projection output, not normalised).
  lpips: forward(x, y) with x, y N x 3 x H x W float32 RGB in [-1, 1]; returns N distances
         (N x 1 x 1 x 1 as the lpips package does).
garmentgen does the preprocessing itself (resize, normalisation); the exported modules must not.
"""
import argparse
import sys


def export_clip(model_name: str, out: str, size: int, check: bool) -> None:
    import torch
    from transformers import CLIPModel

    model = CLIPModel.from_pretrained(model_name).eval()

    class ImageEncoder(torch.nn.Module):
        def __init__(self, clip):
            super().__init__()
            self.vision = clip.vision_model
            self.projection = clip.visual_projection

        def forward(self, x):
            pooled = self.vision(pixel_values=x).pooler_output
            return self.projection(pooled)

    enc = ImageEncoder(model).eval()
    example = torch.rand(2, 3, size, size)
    with torch.no_grad():
        traced = torch.jit.trace(enc, example, check_trace=False)
    traced = torch.jit.freeze(traced)
    traced.save(out)
    if check:
        with torch.no_grad():
            ref = model.get_image_features(pixel_values=example)
            got = torch.jit.load(out)(example)
        err = (ref - got).abs().max().item()
        print(f"{out}: N x {got.shape[1]} embeddings, max difference to get_image_features {err:.2e}")
        if err > 1e-3:
            sys.exit(f"{out}: the exported encoder does not match the model")


def export_lpips(net: str, out: str, check: bool) -> None:
    import torch
    import lpips

    metric = lpips.LPIPS(net=net, verbose=False).eval()

    class Lpips(torch.nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, x, y):
            return self.m(x, y, normalize=False)  # inputs already in [-1, 1]

    wrapper = Lpips(metric).eval()
    a = torch.rand(2, 3, 256, 256) * 2 - 1
    b = torch.rand(2, 3, 256, 256) * 2 - 1
    with torch.no_grad():
        traced = torch.jit.trace(wrapper, (a, b), check_trace=False)
    traced.save(out)
    if check:
        with torch.no_grad():
            ref = metric(a, b)
            got = torch.jit.load(out)(a, b)
        err = (ref - got).abs().max().item()
        print(f"{out}: {tuple(got.shape)} distances, max difference to lpips {err:.2e}")
        if err > 1e-4:
            sys.exit(f"{out}: the exported LPIPS model does not match the package")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="kind", required=True)
    c = sub.add_parser("clip", help="a CLIP-family image encoder from Hugging Face")
    c.add_argument("--model", default="patrickjohncyh/fashion-clip", help="Hugging Face model id or local folder")
    c.add_argument("--size", type=int, default=224, help="input size the tower is traced at")
    c.add_argument("--out", required=True)
    c.add_argument("--no-check", action="store_true", help="skip comparing the export with the model")
    lp = sub.add_parser("lpips", help="an LPIPS network (pip install lpips)")
    lp.add_argument("--net", default="alex", choices=["alex", "vgg", "squeeze"])
    lp.add_argument("--out", required=True)
    lp.add_argument("--no-check", action="store_true")
    a = p.parse_args()
    if a.kind == "clip":
        export_clip(a.model, a.out, a.size, not a.no_check)
    else:
        export_lpips(a.net, a.out, not a.no_check)


if __name__ == "__main__":
    main()
