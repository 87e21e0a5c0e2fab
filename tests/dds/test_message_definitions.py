"""The DDS messages are defined once, in idl/earshot_msgs.idl; the ROS 2 package's .msg
files and docs/DDS.md's tables must say the same, field by field (name and type, in
order), and the two lists of Status states must agree. Standard library only.

    /usr/bin/python3 -m unittest -v test_message_definitions   (from tests/dds)
"""

import re
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
IDL = ROOT / "idl/earshot_msgs.idl"
MSG_DIR = ROOT / "ros/earshot_msgs/msg"
DOC = ROOT / "docs/DDS.md"

# IDL type -> ROS 2 .msg type.
PRIMITIVES = {"int32": "int32", "uint32": "uint32", "uint64": "uint64", "float": "float32",
              "double": "float64", "string": "string", "boolean": "bool"}
# Types of other packages, as a .msg names them.
FOREIGN = {"std_msgs::msg::dds_::Header_": "std_msgs/Header",
           "builtin_interfaces::msg::dds_::Time_": "builtin_interfaces/Time"}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def idl_structs(text):
    """{module path: {struct name: [(field, idl type)]}} of every struct in the file."""
    structs = {}
    for module, body in re.findall(
            r"module\s+(\w+)\s*\{\s*module\s+msg\s*\{\s*module\s+dds_\s*\{(.*?)\}\s*;\s*\}\s*;"
            r"\s*\}\s*;\s*(?=module|\Z)", strip_comments(text), flags=re.S):
        for name, fields in re.findall(r"struct\s+(\w+)\s*\{(.*?)\}\s*;", body, flags=re.S):
            parsed = []
            for decl in filter(None, (d.strip() for d in fields.split(";"))):
                m = re.fullmatch(r"(.+?)\s+(\w+)", " ".join(decl.split()))
                if not m:
                    raise ValueError(f"{IDL}: cannot read the field '{decl}' of {name}")
                parsed.append((m.group(2), m.group(1).replace(" ", "")))
            structs.setdefault(module, {})[name] = parsed
    return structs


def ros_type(idl_type, package):
    m = re.fullmatch(r"sequence<(.+)>", idl_type)
    if m:
        return ros_type(m.group(1), package) + "[]"
    if idl_type in PRIMITIVES:
        return PRIMITIVES[idl_type]
    if idl_type in FOREIGN:
        return FOREIGN[idl_type]
    m = re.fullmatch(rf"{package}::msg::dds_::(\w+)_", idl_type)
    if m:
        return m.group(1)  # same package: the bare name
    raise ValueError(f"{IDL}: no ROS 2 type for '{idl_type}'")


def msg_fields(path):
    fields = []
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            type_, name = line.split()[:2]
            fields.append((name, type_))
    return fields


def doc_tables(text):
    """{type name without '_': [(field, type)]} from the '### `Name_`' tables."""
    tables = {}
    for name, body in re.findall(r"^### `(\w+)_`\n(.*?)(?=^#|\Z)", text, flags=re.S | re.M):
        rows = [line for line in body.splitlines() if line.startswith("| `")]
        tables[name] = [tuple(re.findall(r"`([^`]+)`", row)[:2]) for row in rows]
    return tables


def doc_states(text):
    m = re.search(r"^\| `state` \| `string` \| one of: ([^|]+)\|", text, flags=re.M)
    return [s.strip() for s in m.group(1).split(",")] if m else None


def msg_states(path):
    for line in path.read_text().splitlines():
        m = re.match(r"#\s*one of:\s*(.+)", line)
        if m:
            return [s.strip() for s in m.group(1).split(",")]
    return None


class MessageDefinitions(unittest.TestCase):
    def setUp(self):
        self.structs = idl_structs(IDL.read_text())
        self.ours = self.structs["earshot_msgs"]
        self.doc = DOC.read_text()

    def test_the_idl_defines_the_four_messages(self):
        self.assertEqual(sorted(self.ours), ["Detections_", "LikelihoodMap_", "Source_", "Status_"])
        self.assertEqual(self.structs["std_msgs"]["Header_"],
                         [("stamp", "builtin_interfaces::msg::dds_::Time_"), ("frame_id", "string")])
        self.assertEqual(self.structs["builtin_interfaces"]["Time_"],
                         [("sec", "int32"), ("nanosec", "uint32")])

    def test_the_joint_state_earshotd_reads_is_ros_2s(self):
        # sensor_msgs/msg/JointState as ROS 2 defines it: Header header, string[] name,
        # float64[] position, float64[] velocity, float64[] effort.
        fields = self.structs["sensor_msgs"]["JointState_"]
        self.assertEqual([(f, ros_type(t, "sensor_msgs")) for f, t in fields],
                         [("header", "std_msgs/Header"), ("name", "string[]"),
                          ("position", "float64[]"), ("velocity", "float64[]"),
                          ("effort", "float64[]")])

    def test_every_msg_file_matches_the_idl_field_by_field(self):
        files = sorted(p.stem for p in MSG_DIR.glob("*.msg"))
        self.assertEqual(files, sorted(n[:-1] for n in self.ours))
        for name, fields in self.ours.items():
            with self.subTest(message=name):
                expected = [(f, ros_type(t, "earshot_msgs")) for f, t in fields]
                self.assertEqual(msg_fields(MSG_DIR / f"{name[:-1]}.msg"), expected)

    def test_the_docs_tables_match_the_idl_field_by_field(self):
        tables = doc_tables(self.doc)
        self.assertEqual(sorted(tables), sorted(n[:-1] for n in self.ours))
        for name, fields in self.ours.items():
            with self.subTest(message=name):
                expected = [(f, ros_type(t, "earshot_msgs")) for f, t in fields]
                self.assertEqual(tables[name[:-1]], expected)

    def test_the_status_states_agree(self):
        states = msg_states(MSG_DIR / "Status.msg")
        self.assertIsNotNone(states, "Status.msg lists no states ('# one of: ...')")
        self.assertEqual(doc_states(self.doc), states)
        # What earshotd sends: its own states and the capture's (io/src/capture_loop.cpp).
        self.assertEqual(states, ["running", "recovering", "device lost", "stopping", "stopped"])

    def test_the_checker_sees_a_drift(self):
        # The comparison must be able to fail: a renamed field and a changed type.
        changed = IDL.read_text().replace("uint64 hops_dropped;", "uint32 hops_skipped;")
        status = idl_structs(changed)["earshot_msgs"]["Status_"]
        expected = [(f, ros_type(t, "earshot_msgs")) for f, t in status]
        self.assertNotEqual(msg_fields(MSG_DIR / "Status.msg"), expected)


if __name__ == "__main__":
    unittest.main()
