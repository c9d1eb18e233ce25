"""Decodes a pronk MCAP recording's Protobuf channels with Google's protobuf
runtime (an implementation independent of pronk's writer), from the
FileDescriptorSet each channel's schema record carries.

Input: a JSON file {topic: {"schema": name, "descriptor": hex, "messages":
[hex, ...]}}. Output (stdout): {topic: [message as a dict, ...]}, field
names as in the .proto files, bytes fields base64. Exit 3 where the
protobuf package is missing."""
import json
import sys

try:
    from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory
except ImportError as e:
    print(f"no protobuf package: {e}")
    sys.exit(3)

out = {}
for topic, ch in json.load(open(sys.argv[1])).items():
    fds = descriptor_pb2.FileDescriptorSet.FromString(bytes.fromhex(ch["descriptor"]))
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(ch["schema"]))
    msgs = []
    for h in ch["messages"]:
        m = cls.FromString(bytes.fromhex(h))
        msgs.append(json_format.MessageToDict(m, preserving_proto_field_name=True))
    out[topic] = msgs
print(json.dumps(out))
