"""Runs a ctfit Blender export script against a stand-in for Blender's bpy
module (Blender is not on CI machines) and prints the values the script set,
as JSON. Usage: python3 blender_mock.py SCRIPT.py MAJOR.MINOR"""
import json
import sys
import types


class Socket:
    def __init__(self):
        self.default_value = None


class Inputs(dict):
    def __init__(self, names):
        super().__init__({n: Socket() for n in names})

    def __getitem__(self, name):
        if name not in self:
            raise KeyError(f"Principled BSDF has no input {name!r} in this Blender version")
        return super().__getitem__(name)


COMMON = ["Base Color", "Metallic", "Roughness", "IOR"]
INPUTS = {3: COMMON + ["Specular", "Specular Tint"], 4: COMMON + ["Specular IOR Level", "Specular Tint"]}


class Material(dict):
    def __init__(self, name, major):
        super().__init__()
        self.name = name
        self.use_nodes = False
        bsdf = types.SimpleNamespace(inputs=Inputs(INPUTS[major]))
        self.node_tree = types.SimpleNamespace(nodes={"Principled BSDF": bsdf})


def main():
    script, version = sys.argv[1], sys.argv[2]
    major, minor = (int(x) for x in version.split("."))
    made = {}

    class Materials:
        def get(self, name):
            return made.get(name)

        def new(self, name):
            made[name] = Material(name, major)
            return made[name]

    bpy = types.ModuleType("bpy")
    bpy.data = types.SimpleNamespace(materials=Materials())
    bpy.app = types.SimpleNamespace(version=(major, minor, 0))
    sys.modules["bpy"] = bpy
    code = open(script).read()
    exec(compile(code, script, "exec"), {"__name__": "__main__"})
    out = {}
    for name, m in made.items():
        bsdf = m.node_tree.nodes["Principled BSDF"]
        out[name] = {"use_nodes": m.use_nodes, "ctfit": m.get("ctfit"),
                     "inputs": {k: s.default_value for k, s in bsdf.inputs.items() if s.default_value is not None}}
    print(json.dumps(out))


main()
