#!/usr/bin/env python3
"""garmentgen plug-in (docs/PLUGINS.md) through a running ComfyUI server's HTTP API.

  --image-cmd "python3 tools/plugin_comfyui.py --workflow wf_api.json {prompt} {out}"
  --enhance-cmd "python3 tools/plugin_comfyui.py --workflow sdedit_api.json --image {render} {prompt} {out}"

The workflow is one exported with "Save (API Format)". Every string input equal to
"$PROMPT" is replaced by the prompt and every "$IMAGE" by the uploaded --image. The first image
of the finished prompt's outputs is written to OUT. Server: --server (default 127.0.0.1:8188).
Only the Python standard library is used.
"""
import argparse
import json
import os
import sys
import time
import urllib.parse
import urllib.request
import uuid


def post(server, path, data, content_type="application/json"):
    req = urllib.request.Request(f"http://{server}{path}", data=data, headers={"Content-Type": content_type})
    with urllib.request.urlopen(req) as r:
        return json.loads(r.read())


def upload(server, path):
    boundary = uuid.uuid4().hex
    name = os.path.basename(path)
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"image\"; filename=\"{name}\"\r\n"
            "Content-Type: image/png\r\n\r\n").encode() + open(path, "rb").read() + \
        f"\r\n--{boundary}--\r\n".encode()
    return post(server, "/upload/image", body, f"multipart/form-data; boundary={boundary}")["name"]


def substitute(node, values):
    if isinstance(node, dict):
        return {k: substitute(v, values) for k, v in node.items()}
    if isinstance(node, list):
        return [substitute(v, values) for v in node]
    if isinstance(node, str) and node in values:
        return values[node]
    return node


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--workflow", required=True)
    p.add_argument("--server", default="127.0.0.1:8188")
    p.add_argument("--image")
    p.add_argument("prompt")
    p.add_argument("out")
    a = p.parse_args()
    values = {"$PROMPT": a.prompt}
    if a.image:
        values["$IMAGE"] = upload(a.server, a.image)
    workflow = substitute(json.load(open(a.workflow)), values)
    client = uuid.uuid4().hex
    pid = post(a.server, "/prompt", json.dumps({"prompt": workflow, "client_id": client}).encode())["prompt_id"]
    while True:  # garmentgen's time-out ends a server that never answers
        with urllib.request.urlopen(f"http://{a.server}/history/{pid}") as r:
            h = json.loads(r.read())
        if pid in h:
            break
        time.sleep(1)
    for out in h[pid]["outputs"].values():
        for img in out.get("images", []):
            q = urllib.parse.urlencode({"filename": img["filename"], "subfolder": img["subfolder"], "type": img["type"]})
            with urllib.request.urlopen(f"http://{a.server}/view?{q}") as r:
                data = r.read()
            tmp = a.out + ".part"
            open(tmp, "wb").write(data)
            os.replace(tmp, a.out)
            return 0
    print("plugin_comfyui.py: the workflow produced no image", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
