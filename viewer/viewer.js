// pnsimp's viewer: the input mesh, its simplified bases and their PN surfaces, drawn with WebGL2.
// The PN surface is evaluated on the GPU from the bases' PN export data (docs/pn-export.md), read
// here as a second reader of that format: a vertex shader evaluates each base face's cubic patch
// and quadratic normals on an instanced barycentric grid of N segments per edge, with the
// evaluation rule of the doc (corners from the vertex records, edge points from the edge's `lo`
// end, interior points by the full sums in the doc's order), so neighbouring patches meet.
// No library: WebGL2 directly. The page's data is the JSON in <script id="pnsimp-data">.
'use strict';

(async function () {
  const data = JSON.parse(document.getElementById('pnsimp-data').textContent);

  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out.buffer;
  }

  // --- The PN export (docs/pn-export.md): header, vertex records, face records. -------------
  function readPnExport(buffer) {
    const view = new DataView(buffer);
    const magic = new TextDecoder().decode(new Uint8Array(buffer, 0, 8));
    if (magic !== 'PNSIMPPN') throw new Error('not a pnsimp PN export (magic ' + magic + ')');
    const length = view.getUint32(8, true);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 12, length)));
    if (header.format !== 'pnsimp-pn' || header.version !== 1) throw new Error('unknown PN export ' + header.format + ' ' + header.version);
    if (header.scalar !== 'float32') throw new Error('the viewer reads float32 PN exports');
    const V = header.vertex_count, F = header.face_count;
    const vs = header.vertices.stride, fs = header.faces.stride;
    // Vertex records: position, normal, then the attributes `fields` lists (uv[2], uv1[2],
    // color[4]). Texture: 4 RGBA texels per vertex: position, normal, (uv, uv1), colour.
    const fields = header.vertices.fields.map((f) => f.split('[')[0]);
    const at = {};
    let offset = 0;
    for (const [f, n] of fields.map((f) => [f, { position: 3, normal: 3, uv: 2, uv1: 2, color: 4 }[f] || 0])) { at[f] = offset; offset += 4 * n; }
    const vertexTexels = new Float32Array(V * 16);
    for (let v = 0; v < V; ++v) {
      const o = header.vertices.offset + v * vs, t = 16 * v;
      for (let c = 0; c < 3; ++c) {
        vertexTexels[t + c] = view.getFloat32(o + 4 * c, true);
        vertexTexels[t + 4 + c] = view.getFloat32(o + 12 + 4 * c, true);
      }
      for (const [f, slot, n] of [['uv', 8, 2], ['uv1', 10, 2], ['color', 12, 4]])
        for (let c = 0; c < n; ++c) vertexTexels[t + slot + c] = at[f] === undefined ? (f === 'color' ? 1 : 0) : view.getFloat32(o + at[f] + 4 * c, true);
    }
    const faceMaterial = new Uint32Array(F);
    if (header.face_materials)
      for (let f = 0; f < F; ++f) faceMaterial[f] = view.getUint32(header.face_materials.offset + 4 * f, true);
    // Face records: 3 indices and flags, then 16 vec3s (one RGBA texel each).
    const faceInts = new Uint32Array(F * 4);
    const faceTexels = new Float32Array(F * 16 * 4);
    for (let f = 0; f < F; ++f) {
      const o = header.faces.offset + f * fs;
      for (let k = 0; k < 4; ++k) faceInts[4 * f + k] = view.getUint32(o + 4 * k, true);
      for (let k = 0; k < 16; ++k)
        for (let c = 0; c < 3; ++c) faceTexels[64 * f + 4 * k + c] = view.getFloat32(o + 16 + 12 * k + 4 * c, true);
    }
    return {
      header, V, F, vertexTexels, faceInts, faceTexels, faceMaterial,
      hasUv: at.uv !== undefined, hasColor: at.color !== undefined, materials: header.materials || [],
    };
  }

  // --- GL set-up. -------------------------------------------------------------------------
  const canvas = document.getElementById('view');
  const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    document.getElementById('status').textContent = 'This browser has no WebGL2: the viewer cannot draw.';
    return;
  }

  function compile(type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
    return s;
  }
  function program(vs, fs, feedback) {
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl.VERTEX_SHADER, vs));
    gl.attachShader(p, compile(gl.FRAGMENT_SHADER, fs));
    if (feedback) gl.transformFeedbackVaryings(p, feedback, gl.SEPARATE_ATTRIBS);
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error('program: ' + gl.getProgramInfoLog(p));
    return p;
  }

  const kFacesPerRow = 256;     // 16 texels per face: rows of 4096 texels
  const kVerticesPerRow = 1024; // 4 texels per vertex

  // The PN evaluation (docs/pn-export.md, "Evaluation rule"). Face f = gl_InstanceID; grid point
  // (i, j) at u = i/N, v = j/N, w = 1 - u - v; corner 0 at (0, 0), corner 1 at (N, 0), corner 2
  // at (0, N). Control record k: 0-2 b300 b030 b003, 3-4 b210 b120, 5-6 b021 b012, 7-8 b102 b201,
  // 9 b111, 10-12 n200 n020 n002, 13-15 n110 n011 n101.
  const pnVertexShader = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp usampler2D;
layout(location = 0) in ivec2 a_ij;
layout(location = 1) in uint a_face;  // per instance: the base face (the faces of one material at a time)
uniform int u_N;
uniform sampler2D u_control;
uniform usampler2D u_face;
uniform sampler2D u_vertex;
uniform mat4 u_matrix;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_bary;
out vec2 v_uv;
out vec4 v_color;

vec3 control(int f, int k) { return texelFetch(u_control, ivec2((f % ${kFacesPerRow}) * 16 + k, f / ${kFacesPerRow}), 0).xyz; }
vec4 vertexTexel(uint v, int k) { int i = int(v); return texelFetch(u_vertex, ivec2((i % ${kVerticesPerRow}) * 4 + k, i / ${kVerticesPerRow}), 0); }
vec3 vertexPosition(uint v) { return vertexTexel(v, 0).xyz; }
vec3 vertexNormal(uint v) { return vertexTexel(v, 1).xyz; }
vec3 unit(vec3 n) { float l = length(n); return l > 0.0 ? n * (1.0 / l) : vec3(0.0, 0.0, 1.0); }
bool less(vec3 a, vec3 b) { return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z; }

void main() {
  int f = int(a_face), N = u_N, i = a_ij.x, j = a_ij.y;
  uvec4 face = texelFetch(u_face, ivec2(f % 4096, f / 4096), 0);
  uint corner[3] = uint[3](face.x, face.y, face.z);
  uint flags = face.w;
  float u = float(i) / float(N), v = float(j) / float(N), w = 1.0 - u - v;
  v_bary = vec3(w, u, v);
  vec3 p, n;
  int c = (i == 0 && j == 0) ? 0 : (i == N) ? 1 : (j == N) ? 2 : -1;
  int e = c >= 0 ? -1 : (j == 0) ? 0 : (i + j == N) ? 1 : (i == 0) ? 2 : -1;
  if (c >= 0) {
    p = vertexPosition(corner[c]);
    n = vertexNormal(corner[c]);
  } else if (e >= 0) {
    // Step s from corner e toward corner e+1; the edge is evaluated from its lo end.
    int s = e == 0 ? i : e == 1 ? j : N - j;
    int a = e, b = (e + 1) % 3;
    vec3 pa = control(f, a), pb = control(f, b);
    vec3 ia = control(f, 3 + 2 * e), ib = control(f, 4 + 2 * e);
    vec3 na = control(f, 10 + a), nb = control(f, 10 + b), nm = control(f, 13 + e);
    bool geometric = (flags & ((1u << uint(e)) | (8u << uint(e)))) != 0u;
    bool fromA = geometric ? !less(pb, pa) : corner[a] < corner[b];
    if (!fromA) {
      vec3 t3 = pa; pa = pb; pb = t3;
      t3 = ia; ia = ib; ib = t3;
      t3 = na; na = nb; nb = t3;
      s = N - s;
    }
    float t = float(s) / float(N), r = 1.0 - t;
    p = ((r * r) * r) * pa + (((3.0 * r) * r) * t) * ia + (((3.0 * r) * t) * t) * ib + ((t * t) * t) * pb;
    n = unit(((r * r)) * na + (r * t) * nm + (t * t) * nb);
  } else {
    p = ((w * w) * w) * control(f, 0) + ((u * u) * u) * control(f, 1) + ((v * v) * v) * control(f, 2) +
        (((3.0 * w) * w) * u) * control(f, 3) + (((3.0 * w) * u) * u) * control(f, 4) +
        (((3.0 * w) * w) * v) * control(f, 8) + (((3.0 * u) * u) * v) * control(f, 5) +
        (((3.0 * w) * v) * v) * control(f, 7) + (((3.0 * u) * v) * v) * control(f, 6) +
        (((6.0 * w) * u) * v) * control(f, 9);
    n = unit((w * w) * control(f, 10) + (u * u) * control(f, 11) + (v * v) * control(f, 12) +
             (w * u) * control(f, 13) + (u * v) * control(f, 14) + (w * v) * control(f, 15));
  }
  // Attributes are linear over the patch (docs/pn-export.md): the corners' values by (w, u, v).
  vec3 bw = c == 0 ? vec3(1, 0, 0) : c == 1 ? vec3(0, 1, 0) : c == 2 ? vec3(0, 0, 1) : vec3(w, u, v);
  v_uv = bw.x * vertexTexel(corner[0], 2).xy + bw.y * vertexTexel(corner[1], 2).xy + bw.z * vertexTexel(corner[2], 2).xy;
  v_color = bw.x * vertexTexel(corner[0], 3) + bw.y * vertexTexel(corner[1], 3) + bw.z * vertexTexel(corner[2], 3);
  v_position = p;
  v_normal = n;
  gl_Position = u_matrix * vec4(p, 1.0);
}`;

  // Both surfaces' colour: a plain colour, or a material's look (base colour × texture × vertex
  // colour, all linear; textures are uploaded as sRGB and so sampled linear), lit with a
  // headlight, then shown in sRGB. A mesh without vertex colours passes white.
  const shadingGlsl = `
uniform vec3 u_eye;
uniform vec3 u_color;
uniform int u_look, u_hasTexture;
uniform vec4 u_baseColor;
uniform sampler2D u_texture;
vec3 lit(vec3 n, vec3 position, vec2 uv, vec4 vertexColor) {
  float d = abs(dot(n, normalize(u_eye - position)));
  if (u_look == 0) return u_color * (0.25 + 0.75 * d);
  vec4 a = u_baseColor * vertexColor;
  if (u_hasTexture == 1) a *= texture(u_texture, uv);
  return pow(a.rgb * (0.25 + 0.75 * d), vec3(1.0 / 2.2));
}`;

  const pnFragmentShader = `#version 300 es
precision highp float;
in vec3 v_position;
in vec3 v_normal;
in vec3 v_bary;
in vec2 v_uv;
in vec4 v_color;
uniform float u_wire;
uniform int u_shading;  // 0: lit; 1: RGB = (n + 1) / 2, unlit (as pnsimp render --color normals --no-lighting)
out vec4 colour;
${shadingGlsl}
void main() {
  vec3 n = normalize(v_normal);
  vec3 c = u_shading == 1 ? 0.5 * (n + 1.0) : lit(n, v_position, v_uv, v_color);
  // The base's edges on the curved surface: where a barycentric coordinate is near 0.
  vec3 width = fwidth(v_bary);
  vec3 near = smoothstep(vec3(0.0), 1.5 * width, v_bary);
  float edge = 1.0 - min(min(near.x, near.y), near.z);
  colour = vec4(mix(c, vec3(0.05, 0.05, 0.08), u_wire * edge), 1.0);
}`;

  const feedbackFragmentShader = `#version 300 es
precision highp float;
out vec4 colour;
void main() { colour = vec4(1.0); }`;

  const meshVertexShader = `#version 300 es
precision highp float;
layout(location = 0) in vec3 a_position;
layout(location = 1) in float a_heat;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
uniform mat4 u_matrix;
out vec3 v_position;
out float v_heat;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_position = a_position; v_heat = a_heat; v_uv = a_uv; v_color = a_color;
  gl_Position = u_matrix * vec4(a_position, 1.0);
}`;

  const meshFragmentShader = `#version 300 es
precision highp float;
in vec3 v_position;
in float v_heat;
in vec2 v_uv;
in vec4 v_color;
uniform float u_useHeat;
out vec4 colour;
${shadingGlsl}
vec3 heat(float x) {  // blue (0) - green - red (max), as measure --per-vertex colours
  return vec3(clamp(2.0 * x - 1.0, 0.0, 1.0), 1.0 - abs(2.0 * x - 1.0), clamp(1.0 - 2.0 * x, 0.0, 1.0));
}
void main() {
  vec3 n = normalize(cross(dFdx(v_position), dFdy(v_position)));
  float d = abs(dot(n, normalize(u_eye - v_position)));
  vec3 c = u_useHeat > 0.5 ? heat(clamp(v_heat, 0.0, 1.0)) * (0.25 + 0.75 * d) : lit(n, v_position, v_uv, v_color);
  colour = vec4(c, 1.0);
}`;

  const pnProgram = program(pnVertexShader, pnFragmentShader);
  const feedbackProgram = program(pnVertexShader, feedbackFragmentShader, ['v_position', 'v_uv', 'v_color']);
  const meshProgram = program(meshVertexShader, meshFragmentShader);

  function texture(internal, format, type, texelsPerItem, itemsPerRow, array, channels) {
    const items = array.length / (texelsPerItem * channels);
    const width = texelsPerItem * itemsPerRow, height = Math.max(1, Math.ceil(items / itemsPerRow));
    const padded = new array.constructor(width * height * channels);
    padded.set(array);
    const t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.texImage2D(gl.TEXTURE_2D, 0, internal, width, height, 0, format, type, padded);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    return t;
  }

  // --- The meshes. ------------------------------------------------------------------------
  function box(positions) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < positions.length; i += 3)
      for (let c = 0; c < 3; ++c) {
        lo[c] = Math.min(lo[c], positions[i + c]);
        hi[c] = Math.max(hi[c], positions[i + c]);
      }
    return { lo, hi };
  }

  const input = await (async () => {
    const positions = new Float32Array(bytes(data.input.positions));
    const indices = new Uint32Array(bytes(data.input.indices));
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const pb = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, pb);
    gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    const heat = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, heat);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(positions.length / 3), gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 1, gl.FLOAT, false, 0, 0);
    const V = positions.length / 3;
    const attribute = (location, size, array, fallback) => {
      if (!array) { gl.disableVertexAttribArray(location); gl.vertexAttrib4fv(location, fallback); return; }
      const b = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
    };
    attribute(2, 2, data.input.uvs ? new Float32Array(bytes(data.input.uvs)) : null, [0, 0, 0, 0]);
    attribute(3, 4, data.input.colors ? new Float32Array(bytes(data.input.colors)) : null, [1, 1, 1, 1]);
    // Triangles grouped by material (one draw each with its look), in file order within a group.
    const F = indices.length / 3, material = data.input.face_materials ? new Uint32Array(bytes(data.input.face_materials)) : null;
    const order = [...Array(F).keys()];
    if (material) order.sort((a, b) => material[a] - material[b] || a - b);
    const sorted = new Uint32Array(indices.length), ranges = [];
    order.forEach((f, k) => {
      sorted.set(indices.subarray(3 * f, 3 * f + 3), 3 * k);
      const m = material ? material[f] : -1;
      if (!ranges.length || ranges[ranges.length - 1].m !== m) ranges.push({ m, first: k, count: 0 });
      ranges[ranges.length - 1].count += 1;
    });
    const ib = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, sorted, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    const looks = data.input.materials || [];
    const draws = [];
    for (const r of ranges) {
      const look = looks[r.m] || null;
      draws.push({ first: r.first, count: r.count, color: look ? look.color : [1, 1, 1, 1], texture: look && look.image ? await imageTexture(look) : null });
    }
    return {
      name: data.input.name, positions, count: indices.length, vao, heat, box: box(positions), draws, V,
      hasLook: !!data.input.colors || looks.length > 0, hasUv: !!data.input.uvs,
    };
  })();

  function faceBuffer(ids) {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Uint32Array(ids), gl.STATIC_DRAW);
    return { buffer: b, count: ids.length };
  }
  // A material's base colour texture, from the image bytes the page carries (v up: the image's
  // bottom row is t = 0, so it is flipped on upload).
  async function imageTexture(look) {
    const image = await createImageBitmap(new Blob([new Uint8Array(bytes(look.image))], { type: look.mime }), { imageOrientation: 'flipY' });
    const t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.SRGB8_ALPHA8, gl.RGBA, gl.UNSIGNED_BYTE, image);  // sampled as linear
    gl.generateMipmap(gl.TEXTURE_2D);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
    return t;
  }
  const bases = [];
  for (const b of data.bases) {
    const pn = readPnExport(bytes(b.pn));
    // Faces by material: one draw each with its look (one draw of all faces without materials).
    const looks = b.materials || [];
    const groups = new Map();
    for (let f = 0; f < pn.F; ++f) {
      const m = pn.header.face_materials ? pn.faceMaterial[f] : -1;
      if (!groups.has(m)) groups.set(m, []);
      groups.get(m).push(f);
    }
    const draws = [];
    for (const [m, ids] of [...groups.entries()].sort((x, y) => x[0] - y[0])) {
      const look = looks[m] || null;
      draws.push({
        faces: faceBuffer(ids), color: look ? look.color : [1, 1, 1, 1],
        texture: look && look.image ? await imageTexture(look) : null,
      });
    }
    bases.push({
      name: b.name, faces: pn.F, pn, draws, all: faceBuffer([...Array(pn.F).keys()]),
      hasLook: pn.hasColor || looks.length > 0,
      heat: b.heat ? new Float32Array(bytes(b.heat)) : null, heatMax: b.heat_max || 0,
      control: texture(gl.RGBA32F, gl.RGBA, gl.FLOAT, 16, kFacesPerRow, pn.faceTexels, 4),
      face: texture(gl.RGBA32UI, gl.RGBA_INTEGER, gl.UNSIGNED_INT, 1, 4096, pn.faceInts, 4),
      vertex: texture(gl.RGBA32F, gl.RGBA, gl.FLOAT, 4, kVerticesPerRow, pn.vertexTexels, 4),
    });
  }
  // Binds the per-instance face ids of `faces` to attribute 1 (in the bound vertex array).
  function bindFaces(faces) {
    gl.bindBuffer(gl.ARRAY_BUFFER, faces.buffer);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribIPointer(1, 1, gl.UNSIGNED_INT, 0, 0);
    gl.vertexAttribDivisor(1, 1);
  }

  // The barycentric grid at N: points (i, j) in the order docs/pn-export.md gives (j rows, i
  // within), and its N² triangles with the base face's winding.
  const grids = new Map();
  function grid(N) {
    if (grids.has(N)) return grids.get(N);
    const at = (i, j) => j * (N + 1) - (j * (j - 1)) / 2 + i;
    const ij = [];
    for (let j = 0; j <= N; ++j) for (let i = 0; i + j <= N; ++i) ij.push(i, j);
    const tri = [];
    for (let j = 0; j < N; ++j)
      for (let i = 0; i + j < N; ++i) {
        tri.push(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i + j + 1 < N) tri.push(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Int32Array(ij), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribIPointer(0, 2, gl.INT, 0, 0);
    const e = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, e);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint32Array(tri), gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    const g = { vao, points: ij.length / 2, indices: tri.length };
    grids.set(N, g);
    return g;
  }

  function bindPn(p, base, N) {
    gl.useProgram(p);
    const textures = [['u_control', base.control], ['u_face', base.face], ['u_vertex', base.vertex]];
    textures.forEach(([name, t], unit) => {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, t);
      gl.uniform1i(gl.getUniformLocation(p, name), unit);
    });
    gl.uniform1i(gl.getUniformLocation(p, 'u_N'), N);
  }

  // --- Camera: orbit around the input's box, zoom by distance. ----------------------------
  const centre = [0, 1, 2].map((c) => 0.5 * (input.box.lo[c] + input.box.hi[c]));
  const diagonal = Math.hypot(...[0, 1, 2].map((c) => input.box.hi[c] - input.box.lo[c])) || 1;
  const camera = { yaw: 0.6, pitch: 0.35, distance: 1.6 * diagonal };

  function multiply(a, b) {
    const r = new Float32Array(16);
    for (let i = 0; i < 4; ++i)
      for (let j = 0; j < 4; ++j) {
        let s = 0;
        for (let k = 0; k < 4; ++k) s += a[k * 4 + j] * b[i * 4 + k];
        r[i * 4 + j] = s;
      }
    return r;
  }
  // pnsimp render's orthographic views (src/render/render.cpp, frame_view): the direction toward
  // the viewer, +Y up, the shown points' extents framed with a 4 % margin.
  const renderViews = {
    front: [0, 0, 1], back: [0, 0, -1], left: [-1, 0, 0], right: [1, 0, 0],
    auto: [Math.sin(Math.PI / 6) * Math.cos(Math.PI / 9), Math.sin(Math.PI / 9), Math.cos(Math.PI / 6) * Math.cos(Math.PI / 9)],
  };
  function orthographic(points, view, W, H) {
    const d = renderViews[view];
    const right = normalize(cross([0, 1, 0], d)), up = cross(d, right);
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < points.length; i += 3) {
      const p = [points[i], points[i + 1], points[i + 2]], q = [dot(p, right), dot(p, up), dot(p, d)];
      for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], q[k]); hi[k] = Math.max(hi[k], q[k]); }
    }
    const m = 0.04 * Math.min(W, H), ex = hi[0] - lo[0], ey = hi[1] - lo[1];
    const scale = Math.min(ex > 0 ? (W - 2 * m) / ex : Infinity, ey > 0 ? (H - 2 * m) / ey : Infinity);
    const mid = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
    const depth = 2 * Math.max(ex, ey, hi[2] - lo[2]) + 1e-9;
    // clip = (2 s (p·right − mid_r) / W, 2 s (p·up − mid_u) / H, −(p·d − mid_d) / depth, 1)
    const sx = 2 * scale / W, sy = 2 * scale / H, sz = -1 / depth;
    const matrix = new Float32Array([
      sx * right[0], sy * up[0], sz * d[0], 0, sx * right[1], sy * up[1], sz * d[1], 0, sx * right[2], sy * up[2], sz * d[2], 0,
      -sx * mid[0], -sy * mid[1], -sz * mid[2], 1]);
    const eye = [0, 1, 2].map((c) => mid[0] * right[c] + mid[1] * up[c] + mid[2] * d[c] + 10 * depth * d[c]);
    return { matrix, eye };
  }
  let fixedCamera = null;  // set by setView({ render: ... }): pnsimp render's camera

  function matrices(aspect) {
    if (fixedCamera) return fixedCamera;
    const cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch), cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw);
    const back = [cp * sy, sp, cp * cy];  // from the centre toward the eye
    const eye = [0, 1, 2].map((c) => centre[c] + camera.distance * back[c]);
    const zAxis = back, up = [0, 1, 0];
    const xAxis = normalize(cross(up, zAxis)), yAxis = cross(zAxis, xAxis);
    const view = new Float32Array([
      xAxis[0], yAxis[0], zAxis[0], 0, xAxis[1], yAxis[1], zAxis[1], 0, xAxis[2], yAxis[2], zAxis[2], 0,
      -dot(xAxis, eye), -dot(yAxis, eye), -dot(zAxis, eye), 1]);
    const near = Math.max(1e-4 * diagonal, camera.distance - diagonal), far = camera.distance + diagonal;
    // A 40° field of view across the pane's narrower side, so the mesh fits a tall pane too.
    const f = 1 / Math.tan(0.5 * (40 * Math.PI / 180));
    const fx = aspect >= 1 ? f / aspect : f, fy = aspect >= 1 ? f : f * aspect;
    const proj = new Float32Array([fx, 0, 0, 0, 0, fy, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0]);
    return { matrix: multiply(proj, view), eye };
  }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function normalize(a) { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }

  // --- Drawing. ---------------------------------------------------------------------------
  let shading = 'lit';
  const ui = {
    mode: document.getElementById('mode'), base: document.getElementById('base'), N: document.getElementById('factor'),
    Nlabel: document.getElementById('factor-value'), wire: document.getElementById('wire'), heat: document.getElementById('heat'),
    look: document.getElementById('look'),
    status: document.getElementById('status'),
  };
  bases.forEach((b, k) => {
    const o = document.createElement('option');
    o.value = String(k);
    o.textContent = `${b.name} (${b.faces} faces)`;
    ui.base.appendChild(o);
  });
  if (bases.length === 0) ui.mode.value = 'input';

  function drawInput(m, base) {
    gl.useProgram(meshProgram);
    gl.bindVertexArray(input.vao);
    const useHeat = ui.heat.checked && base && base.heat ? 1 : 0;
    if (useHeat && input.heatOf !== base) {
      const scaled = base.heat.map((d) => (base.heatMax > 0 ? d / base.heatMax : 0));
      gl.bindBuffer(gl.ARRAY_BUFFER, input.heat);
      gl.bufferData(gl.ARRAY_BUFFER, scaled, gl.DYNAMIC_DRAW);
      input.heatOf = base;
    }
    gl.uniformMatrix4fv(gl.getUniformLocation(meshProgram, 'u_matrix'), false, m.matrix);
    gl.uniform3fv(gl.getUniformLocation(meshProgram, 'u_eye'), m.eye);
    gl.uniform3fv(gl.getUniformLocation(meshProgram, 'u_color'), [0.78, 0.74, 0.66]);
    gl.uniform1f(gl.getUniformLocation(meshProgram, 'u_useHeat'), useHeat);
    const look = ui.look.checked && input.hasLook && !useHeat;
    gl.uniform1i(gl.getUniformLocation(meshProgram, 'u_look'), look ? 1 : 0);
    gl.uniform1i(gl.getUniformLocation(meshProgram, 'u_texture'), 3);
    for (const d of look ? input.draws : [{ first: 0, count: input.count / 3, color: [1, 1, 1, 1], texture: null }]) {
      gl.uniform4fv(gl.getUniformLocation(meshProgram, 'u_baseColor'), d.color);
      gl.uniform1i(gl.getUniformLocation(meshProgram, 'u_hasTexture'), d.texture && input.hasUv ? 1 : 0);
      gl.activeTexture(gl.TEXTURE3);
      gl.bindTexture(gl.TEXTURE_2D, d.texture);
      gl.drawElements(gl.TRIANGLES, 3 * d.count, gl.UNSIGNED_INT, 12 * d.first);
    }
  }
  function drawPn(m, base, N) {
    bindPn(pnProgram, base, N);
    const g = grid(N);
    gl.bindVertexArray(g.vao);
    gl.uniformMatrix4fv(gl.getUniformLocation(pnProgram, 'u_matrix'), false, m.matrix);
    gl.uniform3fv(gl.getUniformLocation(pnProgram, 'u_eye'), m.eye);
    gl.uniform3fv(gl.getUniformLocation(pnProgram, 'u_color'), N === 1 ? [0.62, 0.7, 0.8] : [0.55, 0.72, 0.9]);
    gl.uniform1f(gl.getUniformLocation(pnProgram, 'u_wire'), ui.wire.checked ? 1 : 0);
    gl.uniform1i(gl.getUniformLocation(pnProgram, 'u_shading'), shading === 'normals' ? 1 : 0);
    const look = ui.look.checked && base.hasLook;
    gl.uniform1i(gl.getUniformLocation(pnProgram, 'u_look'), look ? 1 : 0);
    gl.uniform1i(gl.getUniformLocation(pnProgram, 'u_texture'), 3);
    for (const d of look ? base.draws : [{ faces: base.all, color: [1, 1, 1, 1], texture: null }]) {
      gl.uniform4fv(gl.getUniformLocation(pnProgram, 'u_baseColor'), d.color);
      gl.uniform1i(gl.getUniformLocation(pnProgram, 'u_hasTexture'), d.texture && base.pn.hasUv ? 1 : 0);
      gl.activeTexture(gl.TEXTURE3);
      gl.bindTexture(gl.TEXTURE_2D, d.texture);
      bindFaces(d.faces);
      gl.drawElementsInstanced(gl.TRIANGLES, g.indices, gl.UNSIGNED_INT, 0, d.faces.count);
    }
  }

  function draw() {
    const w = canvas.clientWidth * devicePixelRatio, h = canvas.clientHeight * devicePixelRatio;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.enable(gl.DEPTH_TEST);
    gl.clearColor(1, 1, 1, 1);
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const base = bases[Number(ui.base.value)] || null, N = Number(ui.N.value), mode = ui.mode.value;
    ui.Nlabel.textContent = String(N);
    const panes = mode === 'side' ? ['input', 'pn'] : [mode];
    panes.forEach((what, k) => {
      const pw = Math.floor(canvas.width / panes.length);
      gl.viewport(k * pw, 0, pw, canvas.height);
      const m = matrices(pw / canvas.height);
      if (what === 'input' || !base) drawInput(m, base);
      else drawPn(m, base, what === 'flat' ? 1 : N);
    });
    gl.bindVertexArray(null);
    const b = base ? `${base.name}: ${base.faces} faces` : 'no base given';
    ui.status.textContent = `${input.name}: ${input.count / 3} faces · ${b}` +
      (base && base.heat ? ` · heat: input vertices to the PN surface at N = 4, max ${base.heatMax.toPrecision(3)} (${(100 * base.heatMax / diagonal).toPrecision(3)} % of the diagonal)` : '');
  }

  // --- Interaction. -----------------------------------------------------------------------
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    camera.yaw -= 0.01 * (e.clientX - drag[0]);
    camera.pitch = Math.max(-1.5, Math.min(1.5, camera.pitch + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    camera.distance = Math.max(0.05 * diagonal, Math.min(20 * diagonal, camera.distance * Math.exp(0.001 * e.deltaY)));
    draw();
  }, { passive: false });
  for (const el of [ui.mode, ui.base, ui.N, ui.wire, ui.heat, ui.look]) el.addEventListener('input', draw);
  window.addEventListener('resize', draw);
  window.addEventListener('keydown', (e) => {  // t: toggle between the input and the PN surface
    if (e.key === 't') { ui.mode.value = ui.mode.value === 'input' ? 'pn' : 'input'; draw(); }
  });

  // --- For tests and scripts: the points the shader evaluates, read back by transform feedback.
  // The points, texture coordinates and colours the shader evaluates for every face of a base at
  // N, face after face, grid point after grid point, read back by transform feedback.
  function evaluateAll(baseIndex, N) {
    const base = bases[baseIndex], g = grid(N), n = base.faces * g.points;
    bindPn(feedbackProgram, base, N);
    gl.bindVertexArray(g.vao);
    bindFaces(base.all);
    const sizes = [3, 2, 4];
    const outs = sizes.map((k) => {
      const b = gl.createBuffer();
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, b);
      gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, n * k * 4, gl.STATIC_READ);
      return b;
    });
    const tf = gl.createTransformFeedback();
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, tf);
    outs.forEach((b, k) => gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, k, b));
    gl.enable(gl.RASTERIZER_DISCARD);
    gl.beginTransformFeedback(gl.POINTS);
    gl.drawArraysInstanced(gl.POINTS, 0, g.points, base.faces);
    gl.endTransformFeedback();
    gl.disable(gl.RASTERIZER_DISCARD);
    outs.forEach((b, k) => gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, k, null));
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
    const result = outs.map((b, k) => {
      const a = new Float32Array(n * sizes[k]);
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, b);
      gl.getBufferSubData(gl.TRANSFORM_FEEDBACK_BUFFER, 0, a);
      gl.deleteBuffer(b);
      return a;
    });
    gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, null);
    gl.deleteTransformFeedback(tf);
    gl.bindVertexArray(null);
    return { position: result[0], uv: result[1], color: result[2] };
  }
  function evaluate(baseIndex, N) { return evaluateAll(baseIndex, N).position; }
  function setView(v) {
    if (v.mode) ui.mode.value = v.mode;
    if (v.base !== undefined) ui.base.value = String(v.base);
    if (v.N) ui.N.value = String(v.N);
    if (v.wire !== undefined) ui.wire.checked = v.wire;
    if (v.heat !== undefined) ui.heat.checked = v.heat;
    if (v.look !== undefined) ui.look.checked = v.look;
    if (v.yaw !== undefined) camera.yaw = v.yaw;
    if (v.pitch !== undefined) camera.pitch = v.pitch;
    if (v.distance !== undefined) camera.distance = v.distance * diagonal;
    if (v.shading) shading = v.shading;
    // { render: { view, width, height } }: the canvas at that size and pnsimp render's
    // orthographic camera for that view, framed on the PN surface's points at the current N.
    if (v.render) {
      const { view, width, height } = v.render;
      canvas.style.flex = 'none';
      canvas.style.width = width + 'px';
      canvas.style.height = height + 'px';
      fixedCamera = orthographic(evaluate(Number(ui.base.value), Number(ui.N.value)), view, width, height);
    } else if (v.render === null) {
      fixedCamera = null;
      canvas.style.flex = canvas.style.width = canvas.style.height = '';
    }
    draw();
  }
  // Where a point is drawn in a single-pane view: CSS pixels from the canvas's top left.
  function project(p) {
    const m = matrices(canvas.width / canvas.height).matrix;
    const clip = [0, 1, 2, 3].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
    return [(0.5 + 0.5 * clip[0] / clip[3]) * canvas.clientWidth, (0.5 - 0.5 * clip[1] / clip[3]) * canvas.clientHeight];
  }
  window.pnsimpView = { evaluate, evaluateAll, setView, project, diagonal, bases: bases.map((b) => ({ name: b.name, faces: b.faces })) };

  draw();
  document.body.dataset.ready = '1';
})();
