#!/usr/bin/env python3
"""garmentgen plug-in (docs/PLUGINS.md) with Hugging Face diffusers, for a machine with the models.

  text2image PROMPT OUT                  --image-cmd   "python3 tools/plugin_diffusers.py text2image {prompt} {out}"
  paint RENDER MASK PROMPT OUT           --painter-cmd "python3 tools/plugin_diffusers.py paint {render} {mask} {prompt} {out}"
  enhance RENDER MASK PROMPT OUT         --enhance-cmd "python3 tools/plugin_diffusers.py enhance {render} {mask} {prompt} {out}"

Models: GG_T2I_MODEL (default stabilityai/stable-diffusion-2-1-base), GG_INPAINT_MODEL
(default stabilityai/stable-diffusion-2-inpainting); GG_ENHANCE_STRENGTH (default 0.3, SDEdit).
Errors go to stderr (its last line is what garmentgen reports) with a non-zero exit.
"""
import os
import sys


def main(argv):
    if len(argv) < 3:
        print("usage: plugin_diffusers.py text2image|paint|enhance ARGS... OUT", file=sys.stderr)
        return 2
    import torch
    from PIL import Image
    device = "cuda" if torch.cuda.is_available() else "cpu"
    dtype = torch.float16 if device == "cuda" else torch.float32
    mode = argv[1]
    if mode == "text2image":
        from diffusers import AutoPipelineForText2Image
        prompt, out = argv[2], argv[3]
        pipe = AutoPipelineForText2Image.from_pretrained(
            os.environ.get("GG_T2I_MODEL", "stabilityai/stable-diffusion-2-1-base"), torch_dtype=dtype).to(device)
        image = pipe(prompt + ", product photo of a single garment, plain white background, front view").images[0]
    elif mode in ("paint", "enhance"):
        render, mask, prompt, out = argv[2], argv[3], argv[4], argv[5]
        init = Image.open(render).convert("RGB")
        if mode == "paint":
            from diffusers import AutoPipelineForInpainting
            pipe = AutoPipelineForInpainting.from_pretrained(
                os.environ.get("GG_INPAINT_MODEL", "stabilityai/stable-diffusion-2-inpainting"),
                torch_dtype=dtype).to(device)
            image = pipe(prompt=prompt, image=init, mask_image=Image.open(mask).convert("L")).images[0]
        else:
            from diffusers import AutoPipelineForImage2Image
            pipe = AutoPipelineForImage2Image.from_pretrained(
                os.environ.get("GG_T2I_MODEL", "stabilityai/stable-diffusion-2-1-base"), torch_dtype=dtype).to(device)
            strength = float(os.environ.get("GG_ENHANCE_STRENGTH", "0.3"))
            image = pipe(prompt=prompt, image=init, strength=strength).images[0]
        image = image.resize(init.size)
    else:
        print(f"plugin_diffusers.py: unknown mode '{mode}'", file=sys.stderr)
        return 2
    tmp = out + ".part.png"
    image.save(tmp)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
