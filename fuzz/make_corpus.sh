#!/usr/bin/env bash
# Builds the seed corpora for the fuzz targets under BUILD/corpus/<target> (default BUILD:
# build-fuzz beside this folder's parent), from ../shared/data and ../shared/golden, the JSON
# examples in docs/ (timeline files, POST /v1/generate bodies) and small hand-made cases. Everything lands in the (git-ignored) build folder: never commit copies of
# ../shared data.
#
#   fuzz/make_corpus.sh [BUILD_DIR]        SHARED=/path/to/shared overrides ../shared
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build-fuzz}
shared=${SHARED:-$root/../shared}
out=$build/corpus
[[ -d $shared/data ]] || { echo "make_corpus.sh: no $shared/data (set SHARED=...)" >&2; exit 2; }

rm -rf "$out"
mkdir -p "$out"/{bvh,npy,texts,tsv,rigmap,bundle,config,tokenizer,timeline,generate}

# --- bvh: real files cut to a few frames, then hand-made edge cases -------------------------------
# cut_bvh IN FRAMES OUT: the HIERARCHY as is, 'Frames: FRAMES', the Frame Time line, FRAMES lines.
cut_bvh() {
    awk -v n="$2" '
        motion == 0 { print; if ($1 == "MOTION") motion = 1; next }
        motion == 1 { print "Frames: " n; motion = 2; next }
        motion == 2 { print; motion = 3; next }
        motion == 3 && k < n { print; k++ }
    ' "$1" > "$3"
}
b1=$shared/data/bandai/dataset-1/data
b2=$shared/data/bandai/dataset-2/data
cmu=$shared/data/cmu/bvh
cut_bvh "$b1/dataset-1_bow_angry_001.bvh" 40 "$out/bvh/bandai1_bow_angry_40f.bvh"
cut_bvh "$b2/dataset-2_walk_normal_002.bvh" 40 "$out/bvh/bandai2_walk_normal_40f.bvh"
cut_bvh "$b2/dataset-2_walk_normal_002.bvh" 3 "$out/bvh/bandai2_walk_normal_3f.bvh"
cut_bvh "$cmu/002_01.bvh" 5 "$out/bvh/cmu_002_01_5f.bvh"
cut_bvh "$cmu/002_01.bvh" 2 "$out/bvh/cmu_002_01_2f.bvh"
sed 's/$/\r/' "$out/bvh/bandai2_walk_normal_3f.bvh" > "$out/bvh/bandai2_walk_normal_3f_crlf.bvh"

cat > "$out/bvh/tiny.bvh" <<'EOF'
HIERARCHY
ROOT Hips
{
	OFFSET 0 0 0
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Spine
	{
		OFFSET 0 10 0
		CHANNELS 3 Zrotation Xrotation Yrotation
		End Site
		{
			OFFSET 0 5 0
		}
	}
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 90 0 0 0 0 10 0 0
1 91 0 5 -5 +2.5 1e1 0 -0
EOF
# Bandai-style: every joint carries position channels equal to its OFFSET (ReplaceOffset), braces
# glued to words, "Frames:1" without a space.
cat > "$out/bvh/replace_glued.bvh" <<'EOF'
HIERARCHY
ROOT joint_Root{
OFFSET 0 0 0
CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
JOINT Hips{
OFFSET 0 92 0
CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
End Site{
OFFSET 1 2 3
}}}
MOTION
Frames:1
Frame Time:0.016667
0 0 0 0 0 0 0 92 0 0 0 0
EOF
# Root with a large OFFSET and displacement channels; zero frames; a joint with no channels.
cat > "$out/bvh/root_offset_0f.bvh" <<'EOF'
HIERARCHY
ROOT Hip
{
  OFFSET 0 105.2 0
  CHANNELS 3 Xposition Yposition Zposition
  JOINT Waist
  {
    OFFSET 0 7.9 0
    CHANNELS 0
    JOINT Spine01
    {
      OFFSET 0 12.5 0.3
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 0 1 0
      }
    }
  }
}
MOTION
Frames : 0
Frame Time : 0.008333
EOF
printf 'HIERARCHY\rROOT A\r{\rOFFSET 0 0 0\rCHANNELS 1 Yrotation\r}\rMOTION\rFrames: 1\rFrame Time: 1\r45\r' \
    > "$out/bvh/bare_cr.bvh"

# --- texts: HumanML3D texts/ID.txt lines --------------------------------------------------------
cat > "$out/texts/walk.txt" <<'EOF'
a man walks forward and then turns around.#a/DET man/NOUN walk/VERB forward/ADV and/CCONJ then/ADV turn/VERB around/ADV#0.0#0.0
a person walks forward slowly#a/DET person/NOUN walk/VERB forward/ADV slowly/ADV#0.0#0.0
the figure takes four steps#the/DET figure/NOUN take/VERB four/NUM step/NOUN#0.0#0.0
EOF
cat > "$out/texts/ranges.txt" <<'EOF'
someone waves with the right hand.#someone/PRON wave/VERB with/ADP the/DET right/ADJ hand/NOUN#1.5#4.0

a person jumps#a/DET person/NOUN jump/VERB#nan#nan
a person kicks#a/DET person/NOUN kick/VERB#0#2.25   
EOF
printf 'a person sits down.#a/DET person/NOUN sit/VERB down/ADP#0.0#3.5\r\nthen stands#then/ADV stand/VERB#3.5#7\r\n' \
    > "$out/texts/crlf.txt"
printf 'no tokens##0.0#0.0' > "$out/texts/no_tokens.txt"

# --- tsv: the real label tables, cut, plus hand-made ones ---------------------------------------
cp "$shared/data/cmu/labels.tsv" "$out/tsv/cmu_labels.tsv"
head -n 30 "$shared/data/bandai/dataset-1/index.tsv" > "$out/tsv/bandai1_index.tsv"
head -n 12 "$shared/data/bandai/dataset-2/index.tsv" > "$out/tsv/bandai2_index.tsv"
printf '\xEF\xBB\xBFpath\tcaption\r\n# a comment\r\n\r\nbvh/a.bvh\twalk forward \r\nsub/b c.bvh\t \r\n' \
    > "$out/tsv/bom_crlf.tsv"
printf 'path\tcontent\tstyle\nx.bvh\twalk\tnormal\n  y.bvh  \t\t\n' > "$out/tsv/empty_cells.tsv"

# --- rigmap: map files for --rig ------------------------------------------------------------------
cat > "$out/rigmap/bandai.map" <<'EOF'
# Bandai Namco, written out
name my_bandai
units cm
up y
forward z
pelvis Hips
L_hip UpperLeg_L
R_hip UpperLeg_R
spine1 lerp Hips Spine 0.5   # comment
L_knee LowerLeg_L
R_knee LowerLeg_R
spine2 lerp Spine Chest 0.5
L_ankle Foot_L
R_ankle Foot_R
spine3 Chest
L_foot Toes_L
R_foot Toes_R
neck Neck
L_collar Shoulder_L
R_collar Shoulder_R
head Head
L_shoulder UpperArm_L
R_shoulder UpperArm_R
L_elbow LowerArm_L
R_elbow LowerArm_R
L_wrist Hand_L
R_wrist Hand_R
EOF
{
    echo "scale 0.0564"
    echo "up z"
    i=0
    for t in PELVIS l_hip r_hip spine1 l_knee r_knee spine2 l_ankle r_ankle spine3 l_foot r_foot \
             neck l_collar r_collar head l_shoulder r_shoulder l_elbow r_elbow l_wrist r_wrist; do
        echo "$t mixamorig:J$i"
        i=$((i + 1))
    done
} > "$out/rigmap/zup_scale.map"
sed -e 's/^units cm/units inch/' -e 's/^up y/up -x/' -e 's/^forward z/forward -y/' -e 's/$/\r/' \
    "$out/rigmap/bandai.map" > "$out/rigmap/inch_crlf.map"

# --- config: PAEConfig JSON ---------------------------------------------------------------------
echo '{}' > "$out/config/empty.json"
cat > "$out/config/defaults.json" <<'EOF'
{
 "batch_size": 32,
 "checkpoint_every": 250,
 "decoder_channels": 256,
 "decoder_kernel": 5,
 "deepphase_kernel": 25,
 "deepphase_phases": 8,
 "encoder_channels": 32,
 "encoder_frames": 64,
 "encoder_hidden": 1024,
 "fps": 20.0,
 "kind": "periodic",
 "lambda_global": 0.0,
 "lambda_local": 1.0,
 "lr_max": 0.0003,
 "lr_min": 1e-05,
 "max_frequency": 30,
 "min_frames": 16,
 "n_phases": 128,
 "seed": 1234,
 "segments.lambda1": 1.0,
 "segments.lambda2": 1.0,
 "segments.lambda3": 0.5,
 "segments.min_length": 10,
 "segments.min_separation": 3,
 "segments.pool_size": 8,
 "sin_only": false,
 "steps": 20000,
 "threads": 0,
 "time_budget_s": 0.0,
 "validate_every": 250,
 "window_frames": 96,
 "window_stride": 48
}
EOF
echo '{"kind": "deepphase", "deepphase_phases": 5, "deepphase_kernel": 31, "sin_only": true, "fps": 30}' \
    > "$out/config/deepphase.json"
echo '{"n_phases": 16, "max_frequency": 8, "time_budget_s": 600.5, "segments.lambda3": 0, "threads": 2}' \
    > "$out/config/small.json"

# --- npy (small golden arrays) and bundle: written by python (no numpy needed) ------------------
find "$shared/golden" -name '*.npy' -size -8k | sort | head -n 12 | while read -r f; do
    cp "$f" "$out/npy/golden_$(basename "$f")"
done
python3 - "$out" <<'EOF'
import json, struct, sys, zlib
out = sys.argv[1]

def npy(path, descr, shape, values, version=1, quote="'"):
    q = quote
    shape_s = "(" + ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    d = "{%sdescr%s: %s%s%s, %sfortran_order%s: False, %sshape%s: %s, }" % (
        q, q, q, descr, q, q, q, q, q, shape_s)
    pre = 10 if version == 1 else 12
    d += " " * ((64 - (pre + len(d) + 1) % 64) % 64) + "\n"
    fmt = {"f4": "f", "f8": "d", "i4": "i", "i8": "q"}[descr[1:]]
    end = ">" if descr[0] == ">" else "<"
    data = struct.pack(end + fmt * len(values), *values)
    head = b"\x93NUMPY" + bytes([version, 0])
    head += struct.pack("<H" if version == 1 else "<I", len(d))
    with open(path, "wb") as f:
        f.write(head + d.encode("latin1") + data)

npy(f"{out}/npy/f4_2x3.npy", "<f4", (2, 3), [0, 1.5, -2, 3e7, 1e-3, 7])
npy(f"{out}/npy/f8_be.npy", ">f8", (4,), [1, 2, 3.25, -0.0])
npy(f"{out}/npy/i8_v2.npy", "<i8", (3, 1), [1, -2, 2**40], version=2)
npy(f"{out}/npy/i4_v3_dq.npy", "<i4", (2, 2, 1), [5, 6, 7, -8], version=3, quote='"')
npy(f"{out}/npy/scalar.npy", "<f4", (), [42.0])
npy(f"{out}/npy/empty.npy", "<f8", (0, 263), [])

def bundle(path, entries, doc="{}", extra_meta=None, version="1"):
    meta = {"format": "phasefusion-bundle", "format_version": version, "phasefusion": doc}
    meta.update(extra_meta or {})
    header, data = {}, b""
    for name, dtype, shape, raw in entries:
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        meta["crc32." + name] = "%08x" % (zlib.crc32(raw) & 0xFFFFFFFF)
        data += raw
    header = {"__metadata__": meta, **header}
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - (8 + len(text)) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + data)

f32 = lambda *v: struct.pack("<%df" % len(v), *v)
bundle(f"{out}/bundle/empty.bundle", [])
bundle(f"{out}/bundle/pae.bundle",
       [("pae.w", "F32", [2, 3], f32(1, 2, 3, 4, 5, 6)), ("pae.b", "F32", [3], f32(0, 0.5, -1)),
        ("vocab", "U8", [5], b"a b c"), ("step", "I64", [], struct.pack("<q", 1234))],
       doc=json.dumps({"config": {"n_phases": 4}, "commit": "abc"}), extra_meta={"note": "x"})
bundle(f"{out}/bundle/odd_align.bundle",
       [("u", "U8", [3], b"xyz"), ("h", "F16", [2], b"\x00\x3c\x00\xc0"), ("d", "F64", [1], struct.pack("<d", 2.5)),
        ("i", "I32", [2, 1], struct.pack("<ii", -1, 7)), ("z", "F32", [0, 4], b"")])
EOF

# --- tokenizer: every CLIP golden caption as raw UTF-8, plus broken bytes and mojibake ----------
python3 - "$shared/golden/clip_tokens.jsonl" "$out/tokenizer" <<'EOF'
import json, sys
src, dst = sys.argv[1], sys.argv[2]
with open(src, encoding="utf-8") as f:
    for i, line in enumerate(f, 1):
        if line.strip():
            with open(f"{dst}/golden_{i:03d}.txt", "wb") as out:
                out.write(json.loads(line)["text"].encode("utf-8", "surrogatepass"))
extra = {
    "invalid_utf8": b"a person \xff\xfe walks \xc3 \xed\xa0\x80\xed\xb0\x80 \xf4\x90\x80\x80 \xc0\x80",
    "mojibake_layers": "\u00c3\u0192\u00c2\u00a9 voil\u00c3 la \u00e2\u20ac\u0153q\u00e2\u20ac\ufffd".encode(),
    "c1_and_lossy": b"\xc2\x85\xc2\x9d\x1a?\xc3?",
    "entities": b"&amp;amp; &notit; &#x110000; &#0; &EACUTE; <b>&lt;</b>\n&amp;",
    "escapes": b"\x1b[31;1mred\x1b[0m\r\n\xe2\x80\xa8\xef\xbb\xbf\xef\xbc\xa1",
    "specials": b"<|startoftext|><|ENDOFTEXT|>'S 'll \xc5\xbf'\xc5\xbf",
}
for name, data in extra.items():
    with open(f"{dst}/{name}.txt", "wb") as out:
        out.write(data)
EOF

# --- timeline and generate: the JSON examples in the docs, then variants and edge cases ----------
# The ```json blocks of the "Timeline files" section of docs/formats.md are timeline seeds, those of
# the "POST /v1/generate" section of docs/serve.md generate seeds; each is also rewritten into the
# other format (segments <-> prompts), so both targets start from both examples.
python3 - "$root/docs" "$out" <<'EOF'
import json, re, sys
docs, out = sys.argv[1], sys.argv[2]

def json_blocks(path, heading):
    # The ```json blocks under the first heading containing `heading`, up to the next heading of
    # the same or a higher level.
    blocks, level, cur = [], None, None
    for line in open(path, encoding="utf-8").read().split("\n"):
        m = re.match(r"(#+) ", line)
        if cur is None and m:
            if level is not None and len(m.group(1)) <= level:
                break
            if level is None and heading in line:
                level = len(m.group(1))
            continue
        if level is None:
            continue
        if cur is None and line.strip() == "```json":
            cur = []
        elif cur is not None and line.strip() == "```":
            blocks.append("\n".join(cur) + "\n")
            cur = None
        elif cur is not None:
            cur.append(line)
    if not blocks:
        sys.exit(f"make_corpus.sh: no ```json block under '{heading}' in {path}")
    return blocks

def write(target, name, text):
    with open(f"{out}/{target}/{name}.json", "w", encoding="utf-8") as f:
        f.write(text)

for i, text in enumerate(json_blocks(f"{docs}/formats.md", "Timeline files")):
    write("timeline", f"formats_md_{i}", text)
    t = json.loads(text)
    t["prompts"] = t.pop("segments")
    write("generate", f"from_formats_md_{i}", json.dumps(t) + "\n")
for i, text in enumerate(json_blocks(f"{docs}/serve.md", "POST /v1/generate")):
    write("generate", f"serve_md_{i}", text)
    b = json.loads(text)
    for k in ("steps", "sampler", "eta", "pose_guidance", "format"):  # the request's own keys
        b.pop(k, None)
    b["segments"] = b.pop("prompts")
    write("timeline", f"from_serve_md_{i}", json.dumps(b) + "\n")

# Hand-made, in both formats: the limits' edges, every flag, a mix without weight, non-ASCII text.
hand = {
    "minimal": {"segments": [{"text": "a person walks", "seconds": 1}]},
    "loop_in_place": {"loop": True, "in_place": True, "cleanup": False, "fps": 240, "tempo": 0.5,
                      "segments": [{"text": "a person jogs in place", "frames": 72000,
                                    "seed": 4611686018427387904}]},
    "mix_edges": {"seed": 0, "guidance": 0, "blend_frames": 0, "tempo": 2,
                  "segments": [{"text": "  walks  ", "seconds": 3600, "mix": {"text": "x"}},
                               {"text": "caf\u00e9 \u6b69\u304f \U0001f600", "frames": 1, "blend_frames": 200,
                                "guidance": 20, "mix": {"text": "b", "weight": 1}}]},
}
for name, t in hand.items():
    write("timeline", name, json.dumps(t, ensure_ascii=False) + "\n")
    g = dict(t)
    g["prompts"] = g.pop("segments")
    write("generate", name, json.dumps(g, ensure_ascii=False) + "\n")
# The strict reader: a repeated key, integers as float literals, unknown keys near known ones,
# escapes; and the request's own fields and defaults.
write("timeline", "repeated_key", '{"segments": [{"text": "a", "seconds": 1, "seconds": 2}]}\n')
write("timeline", "float_frames", '{"fps": 1e2, "segments": [{"text": "a", "frames": 6e1}]}\n')
write("timeline", "typo_keys", '{"segmnts": [], "temp": 1, "segments": [{"txt": "a"}]}\n')
write("timeline", "escapes", '{"segments": [{"text": "\\u00e9\\ud83d\\ude00\\n\\t\\"", "seconds": 0.05}]}\n')
write("generate", "no_length", '{"prompts": [{"text": "a person waves"}], "format": "bvh", "steps": 100}\n')
write("generate", "sampler_ddpm", '{"prompts": [{"text": "a"}, {"text": "b", "frames": 40}], "sampler": "ddpm"}\n')
write("generate", "segments_key", '{"prompts": [{"text": "a"}], "segments": []}\n')
write("generate", "limits", '{"prompts": [{"text": "a", "seconds": 60}, {"text": "b", "seconds": 60}], '
      '"fps": 120, "eta": 1, "pose_guidance": 20, "format": "npy"}\n')
EOF

chmod -R u+w "$out"
for d in "$out"/*/; do
    printf '%-8s %3d files %8d bytes\n' "$(basename "$d")" "$(find "$d" -type f | wc -l)" \
        "$(cat "$d"/* | wc -c)"
done
