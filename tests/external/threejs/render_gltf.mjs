#!/usr/bin/env node
// Renders a glTF material with the real three.js (GLTFLoader + WebGLRenderer)
// in headless Chromium, in ctfit's render geometry, and writes the linear
// float image (.exr through /usr/bin/python3 + OpenImageIO, or .pfm).
//
//   node render_gltf.mjs --gltf material.gltf [options] -o out.exr
//   node render_gltf.mjs --material base=0.6,0.4,0.2 roughness=0.5 metallic=0 \
//        ior=1.5 specular=1 specularColor=1,1,1 [options] -o out.exr
// options: --light X,Y,Z (toward the light, camera frame; 0.3,0.4,1)
//          --size W or WxH (256)   --circle CX,CY,R (centred, R = 0.4 min(W,H))
//          --supersample K (4: K x K samples per pixel at (col+(i+0.5)/K, ...))
//          --segments N (1024: the sphere's segments around its rim)
//          --intensity S (1: the light's intensity, e.g. an export's extras.ctfit.scale)
//
// Scene (docs/external-renderers.md): world units are pixels, x = col,
// y = -row, z toward the camera; an OrthographicCamera covers the image, so
// the sphere (cx, -cy, 0) of radius R has ctfit's circle as silhouette and
// its normals are ctfit's n. One DirectionalLight of intensity 1 (irradiance 1
// on a surface facing it, as ctfit's Is = 1), no environment, no tone mapping,
// linear output into a float render target. Only glTF materials[0] is used
// (through GLTFLoader's parser, so MeshStandard/PhysicalMaterial is set up
// exactly as for any glTF); the file's own mesh is ignored.
// Exit codes: 0 written, 77 Chromium/three/puppeteer missing, 1 error.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import readline from 'node:readline';
import os from 'node:os';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const tools = process.env.CTFIT_TOOLS_DIR || path.resolve(here, '../../../.tools');
const skip = (why) => { console.error(`render_gltf: SKIP: ${why}`); process.exit(77); };
const fail = (why) => { console.error(`render_gltf: ${why}`); process.exit(1); };

// ---- arguments: one job from the command line, or one per line of --batch
// FILE (the same options; one browser for all: its start is most of the time).
const nums = (s) => s.split(/[,x]/).map(Number);
function parseJob(args) {
  const opt = { light: '0.3,0.4,1', size: '256', supersample: '4', segments: '1024', intensity: '1' };
  const materialKeys = {};
  for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === '-o') opt.output = args[++i];
    else if (a === '--material') {
      while (i + 1 < args.length && !args[i + 1].startsWith('-')) {
        const [k, v] = args[++i].split('=');
        materialKeys[k] = v.split(',').map(Number);
      }
    } else if (a.startsWith('--')) opt[a.slice(2)] = args[++i];
    else throw new Error(`unexpected argument ${a}`);
  }
  if (!opt.output || (!opt.gltf && !Object.keys(materialKeys).length))
    throw new Error('usage: render_gltf.mjs (--gltf FILE | --material key=value...) [--light X,Y,Z] ' +
         '[--size WxH] [--circle CX,CY,R] [--supersample K] [--intensity S] -o OUT.exr|.pfm; or --batch FILE');
  const [W, H = W] = nums(opt.size);
  const [cx, cy, R] = opt.circle ? nums(opt.circle) : [W / 2, H / 2, 0.4 * Math.min(W, H)];
  return { output: opt.output, W, H, cx, cy, R, light: nums(opt.light), K: Number(opt.supersample),
           segments: Number(opt.segments), intensity: Number(opt.intensity),
           gltf: opt.gltf ? fs.readFileSync(opt.gltf, 'utf8') : JSON.stringify(materialGltf(materialKeys)) };
}

// A minimal glTF holding just the material, for --material (the glTF 2.0
// names; extensions only when a key asks for them, as an exporter would).
function materialGltf(m) {
  const one = (k, d) => (m[k] ? m[k][0] : d);
  const material = {
    pbrMetallicRoughness: {
      baseColorFactor: [...(m.base || [1, 1, 1]), 1],
      metallicFactor: one('metallic', 1), roughnessFactor: one('roughness', 1),
    },
    extensions: {},
  };
  if (m.ior) material.extensions.KHR_materials_ior = { ior: m.ior[0] };
  if (m.specular || m.specularColor)
    material.extensions.KHR_materials_specular = {
      specularFactor: one('specular', 1), specularColorFactor: m.specularColor || [1, 1, 1] };
  return { asset: { version: '2.0' }, extensionsUsed: Object.keys(material.extensions),
           materials: [material] };
}
// Jobs: the command line's, or --batch FILE's lines ('-': standard input, read
// as lines arrive, so a caller can start the browser while it prepares inputs).
const argv = process.argv.slice(2);
async function* allJobs() {
  if (argv[0] !== '--batch') { yield parseJob(argv); return; }
  const input = argv[1] === '-' ? process.stdin : fs.createReadStream(argv[1]);
  for await (const line of readline.createInterface({ input, crlfDelay: Infinity }))
    if (line.trim() && !line.startsWith('#')) yield parseJob(line.trim().split(/\s+/));
}
if (argv[0] !== '--batch') {  // usage errors before the browser starts
  try { parseJob(argv); } catch (e) { fail(e.message); }
}

// ---- prerequisites
const require = createRequire(path.join(tools, 'package.json'));
let puppeteer;
try { puppeteer = (await import(require.resolve('puppeteer-core'))).default; }
catch { skip(`puppeteer-core not installed under ${tools} (scripts/setup)`); }
const threeDir = path.join(tools, 'node_modules/three');
if (!fs.existsSync(path.join(threeDir, 'build/three.module.js')))
  skip(`three not installed under ${tools} (scripts/setup)`);
const browserPath = [process.env.CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser',
  '/usr/bin/google-chrome'].find((p) => p && fs.existsSync(p));
if (!browserPath) skip('no chromium (apt-get install chromium)');

// ---- the page: served with three from node_modules (module imports need http)
const page = `<!doctype html><script type="importmap">{"imports":{"three":"/three/build/three.module.js",
"three/addons/":"/three/examples/jsm/"}}</script><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
const renderer = new THREE.WebGLRenderer({ antialias: false });  // one context for all jobs
renderer.toneMapping = THREE.NoToneMapping;
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
window.renderSphere = async (p) => {
  const t0 = performance.now();
  const gltf = await new Promise((ok, bad) => new GLTFLoader().parse(p.gltf, '/', ok, bad));
  const material = await gltf.parser.getDependency('material', 0);
  const w = p.W * p.K, h = p.H * p.K;           // the supersampled image, in sub-pixels
  const scene = new THREE.Scene();              // background and environment null: black
  // Poles along z: the silhouette is the equator, 'segments' chords around it.
  const geometry = new THREE.SphereGeometry(p.R, p.segments, p.segments / 2);
  geometry.rotateX(Math.PI / 2);
  const mesh = new THREE.Mesh(geometry, material);
  mesh.position.set(p.cx, -p.cy, 0);
  scene.add(mesh);
  const sun = new THREE.DirectionalLight(0xffffff, p.intensity);
  sun.position.set(...p.light).normalize();     // target at the origin: direction only
  scene.add(sun);
  // Pixel units: x = col in [0, W], y = -row in [-H, 0].
  const camera = new THREE.OrthographicCamera(0, p.W, 0, -p.H, 0.1, 4 * p.R + 10);
  camera.position.set(0, 0, 2 * p.R + 5);
  const target = new THREE.WebGLRenderTarget(w, h, { type: THREE.FloatType });
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  // Box-downsample K x K on the GPU (reading back only W x H floats is what is
  // slow under SwiftShader): one texel per pixel, the mean of its K x K samples.
  const small = new THREE.WebGLRenderTarget(p.W, p.H, { type: THREE.FloatType });
  const box = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3, uniforms: { samples: { value: target.texture } },
    vertexShader: 'in vec3 position; void main() { gl_Position = vec4(position, 1.0); }',
    defines: { K: p.K },  // samples per pixel side
    fragmentShader: 'precision highp float; uniform highp sampler2D samples; out vec4 color;' +
      'void main() { vec3 sum = vec3(0.0); ivec2 o = ivec2(gl_FragCoord.xy) * K;' +
      '  for (int j = 0; j < K; ++j) for (int i = 0; i < K; ++i)' +
      '    sum += texelFetch(samples, o + ivec2(i, j), 0).rgb;' +
      '  color = vec4(sum / float(K * K), 1.0); }' }));
  renderer.setRenderTarget(small);
  renderer.render(box, new THREE.Camera());
  const px = new Float32Array(p.W * p.H * 4);
  renderer.readRenderTargetPixels(small, 0, 0, p.W, p.H, px);
  [target, small, geometry, material, box.geometry, box.material].forEach((x) => x.dispose());
  // WebGL rows run bottom-up, the image's top-down.
  const out = new Float32Array(p.W * p.H * 3);
  for (let y = 0; y < p.H; ++y) for (let x = 0; x < p.W; ++x)
    for (let c = 0; c < 3; ++c) out[3 * ((p.H - 1 - y) * p.W + x) + c] = px[4 * (y * p.W + x) + c];
  const bytes = new Uint8Array(out.buffer);
  let s = ''; for (let i = 0; i < bytes.length; i += 0x8000)
    s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  const gl = renderer.getContext();
  return { ms: Math.round(performance.now() - t0), data: btoa(s), material: material.type,
           gl: gl.getParameter(gl.VERSION), float: renderer.extensions.has('EXT_color_buffer_float') };
};
window.ready = true;
</script>`;
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split('?')[0]);
  if (url === '/favicon.ico') { res.statusCode = 204; return res.end(); }
  if (url === '/') { res.setHeader('content-type', 'text/html'); return res.end(page); }
  const file = path.join(threeDir, path.normalize(url.replace(/^\/three\//, '/')));
  if (!url.startsWith('/three/') || !fs.existsSync(file)) { res.statusCode = 404; return res.end(); }
  res.setHeader('content-type', 'text/javascript');
  fs.createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));

let browser;
try {
  // SwiftShader gives WebGL2 with float render targets headless (no GPU).
  const t0 = Date.now();
  browser = await puppeteer.launch({ executablePath: browserPath, headless: true,
    args: ['--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox'] });
  const t1 = Date.now();
  const tab = await browser.newPage();
  tab.on('console', (m) => {
    if (['error', 'warn', 'warning'].includes(m.type())) console.error(`render_gltf: page: ${m.text()}`);
  });
  // A module that fails to load leaves window.ready unset: fail at once, not at the timeout.
  let loadError = null;
  tab.on('response', (r) => { if (r.status() >= 400) loadError = `${r.url()}: HTTP ${r.status()}`; });
  tab.on('pageerror', (e) => { loadError = e.message; console.error(`render_gltf: page: ${e.message}`); });
  await tab.goto(`http://127.0.0.1:${server.address().port}/`);
  let poll;
  await Promise.race([tab.waitForFunction('window.ready === true', { timeout: 30000, polling: 50 }),
    new Promise((_, bad) => { poll = setInterval(() => loadError && bad(new Error(loadError)), 100); })])
    .finally(() => clearInterval(poll));
  if (process.env.CTFIT_THREE_TIMING) console.error(`render_gltf: launch ${t1 - t0} ms, page ${Date.now() - t1} ms`);
  for await (const job of allJobs()) {
    const r = await tab.evaluate((p) => window.renderSphere(p), job);
    if (!r.float) throw new Error('WebGL has no EXT_color_buffer_float: no float render target');
    writeImage(job, Buffer.from(r.data, 'base64'));
    console.error(`render_gltf: ${r.material} (${r.gl}), ${job.W}x${job.H}, ${job.K}x${job.K} samples, ${r.ms} ms -> ${job.output}`);
  }
} catch (e) {
  console.error(`render_gltf: ${e.stack || e}`);
  process.exitCode = 1;
} finally {  // close the browser on errors too
  if (browser) await browser.close();
  server.close();
}

// .pfm directly (bottom-up rows, little-endian); .exr and others via OIIO.
function writeImage({ output: file, W, H }, rgb) {
  const pfm = file.endsWith('.pfm') ? file : path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'three-')), 'i.pfm');
  const rows = [];
  for (let y = H - 1; y >= 0; --y) rows.push(rgb.subarray(12 * W * y, 12 * W * (y + 1)));
  fs.writeFileSync(pfm, Buffer.concat([Buffer.from(`PF\n${W} ${H}\n-1.0\n`), ...rows]));
  if (pfm === file) return;
  execFileSync('/usr/bin/python3', ['-c', `import sys, OpenImageIO as oiio
b = oiio.ImageBuf(sys.argv[1])
if not b.write(sys.argv[2], oiio.FLOAT): sys.exit(b.geterror())`, pfm, file], { stdio: 'inherit' });
  fs.rmSync(path.dirname(pfm), { recursive: true });
}
