"""The generator's side of ProcSpace's protocol (docs/FORMATS.md, "Generator protocol"), shared by the
Blender generators here: stdout becomes the reply channel, then every request line gets one reply line."""
import json
import os
import sys

import numpy as np

if "bool" not in vars(np):
    np.bool = bool  # Debian's Blender 3.4 glTF code uses np.bool, which numpy 1.24 removed

PROTOCOL = "procspace-generator-1"


def reply_channel():
    """The protocol's channel (the real stdout); everything printed after this goes to stderr."""
    reply = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    return reply


def serve(reply, make):
    """Says ready, then answers each request on stdin after make(params, out) wrote the .glb at out; an
    exception fails that request only."""

    def send(message):
        reply.write(json.dumps(message) + "\n")
        reply.flush()

    send({"ready": True, "protocol": PROTOCOL})
    for line in sys.stdin:
        request = json.loads(line)
        try:
            make(request["params"], request["out"])
            send({"id": request["id"], "glb": request["out"]})
        except Exception as e:  # the request fails, the generator stays up
            send({"id": request["id"], "error": f"{type(e).__name__}: {e}"})
