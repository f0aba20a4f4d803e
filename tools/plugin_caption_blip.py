#!/usr/bin/env python3
"""garmentgen --caption-cmd plug-in (docs/PLUGINS.md): a BLIP caption of the garment picture.

  --caption-cmd "python3 tools/plugin_caption_blip.py {image} {out}"

Model: GG_CAPTION_MODEL (default Salesforce/blip-image-captioning-base), transformers + torch.
"""
import os
import sys


def main(argv):
    if len(argv) != 3:
        print("usage: plugin_caption_blip.py IMAGE OUT", file=sys.stderr)
        return 2
    import torch
    from PIL import Image
    from transformers import BlipForConditionalGeneration, BlipProcessor
    name = os.environ.get("GG_CAPTION_MODEL", "Salesforce/blip-image-captioning-base")
    processor = BlipProcessor.from_pretrained(name)
    model = BlipForConditionalGeneration.from_pretrained(name)
    inputs = processor(images=Image.open(argv[1]).convert("RGB"), text="a photo of", return_tensors="pt")
    with torch.no_grad():
        ids = model.generate(**inputs, max_new_tokens=40)
    caption = processor.decode(ids[0], skip_special_tokens=True)
    tmp = argv[2] + ".part"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(caption + "\n")
    os.replace(tmp, argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
