"""Writes a copy of an exported scene whose materials are Blender's default Principled BSDF
(Roughness 0.5, IOR 1.5, Specular IOR Level 0.5) with each material's diffuse colour as
Base Color: what a scene built with Blender's default material exports. For timing the
path tracer on such scenes against the course scenes' Diffuse + Glossy materials (every
material must have a Diffuse lobe, as the course scenes' do; the others are dropped):

    python3 bench/principled_variant.py target/bench/stq/Test1.txt /tmp/t1p.txt
"""
import sys


def main():
    src, dst = sys.argv[1], sys.argv[2]
    lines = open(src).read().split("\n")
    out, i, base = [], 0, ["0.8", "0.8", "0.8"]
    while i < len(lines):
        line = lines[i]
        if line.startswith("material_diffuse "):
            base = line.split()[1:4]
        if line.startswith("material_bsdf_"):
            # A lobe block: the keyword with its row count, then the rows.
            if line.startswith("material_bsdf_diffuse "):
                row = ["1.0", *base, "0.0", "0.5", "1.5", "0.0", "0.5", "0.0", "0.03", "1.5"]
                out += ["material_bsdf_principled 1", " ".join(row + ["0", "0", "0", "0", "1.0", "0"])]
            i += 1 + int(line.split()[1])
            continue
        out.append(line)
        i += 1
    open(dst, "w").write("\n".join(out))


if __name__ == "__main__":
    main()
