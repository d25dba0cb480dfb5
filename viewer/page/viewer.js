// The dmesh viewer page: shows the baked glTF files of window.dmeshData (one, or two when
// `dmesh compare` wrote the page) from the scene's camera, with orbit, zoom and walk controls,
// shaded / flat / mesh-edge modes and an exposure slider. State in the URL hash:
//   #mode=shaded|flat|wire&exposure=STOPS&mesh=NAME&ui=0
// window.dmeshReady is set to the hash once a frame showing that state has been drawn;
// window.dmeshFrames counts the frames drawn.
import * as THREE from 'three';
import {GLTFLoader} from 'three/addons/loaders/GLTFLoader.js';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';
import {LineMaterial} from 'three/addons/lines/LineMaterial.js';
import {LineSegments2} from 'three/addons/lines/LineSegments2.js';
import {LineSegmentsGeometry} from 'three/addons/lines/LineSegmentsGeometry.js';

// The overlay colours of `dmesh view --mode wire` (display-linear, as in viewer/renderer.cpp
// overlayColour): the PNGs and this page both write their sRGB encoding.
const OVERLAY = {
  d0: [1, 0, 1],
  ev: [1, 0.85, 0],
  ve: [1, 0.85, 0],
  eee: [0, 0.9, 1],
  boundary: [1, 1, 1],
  refinement: [0.35, 0.35, 0.35],
};
const LEGEND = [
  ['D0 (contact)', 'd0'],
  ['EV/VE', 'ev'],
  ['EEE', 'eee'],
  ['boundary', 'boundary'],
  ['refinement', 'refinement'],
];
const CURVES = ['d0', 'ev', 've', 'eee'];
const LINE_WIDTH = 1.5;  // pixels, as dmesh view's default --line-width
const MODES = ['shaded', 'flat', 'wire'];

const data = window.dmeshData;
const message = document.getElementById('message');

function fail(what, err) {
  const text = what + ': ' + (err && err.message ? err.message : String(err));
  message.textContent = text;
  console.error(text);
}

function colour(rgb) {
  return new THREE.Color().setRGB(rgb[0], rgb[1], rgb[2], THREE.LinearSRGBColorSpace);
}

function decodeBase64(s) {
  const bin = atob(s);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

// The surface: the radiosity B (or, without the _RADIOSITY attribute, the display colour)
// times `gain`, clamped to [0, 1] per fragment, then encoded for the output (sRGB).
function surfaceMaterial() {
  return new THREE.ShaderMaterial({
    uniforms: {gain: {value: 1}},
    vertexShader: `
      attribute vec3 value;
      varying vec3 vValue;
      void main() {
        vValue = value;
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      }`,
    fragmentShader: `
      uniform float gain;
      varying vec3 vValue;
      void main() {
        gl_FragColor = linearToOutputTexel(vec4(clamp(vValue * gain, 0.0, 1.0), 1.0));
      }`,
    side: THREE.FrontSide,
    // Behind the lines drawn on the surface.
    polygonOffset: true,
    polygonOffsetFactor: 1,
    polygonOffsetUnits: 1,
  });
}

// Lines of LINE_WIDTH pixels (WebGL's own lines are one pixel wide at most), drawn as
// triangles: pulled towards the camera by `order` depth steps, so that where two kinds of lines
// lie on one edge the one of higher order is seen, as in dmesh view (curves over boundaries
// over refinement edges).
function lineMaterial(rgb, order) {
  return new LineMaterial({
    color: colour(rgb),
    linewidth: LINE_WIDTH,
    toneMapped: false,
    polygonOffset: order > 0,
    polygonOffsetFactor: -order,
    polygonOffsetUnits: -2 * order,
  });
}

// One glTF written by dmesh, split into what each mode draws.
class Solution {
  constructor(entry, gltf) {
    this.name = entry.name;
    this.label = entry.label || entry.name;
    const extras = (gltf.parser.json.asset && gltf.parser.json.asset.extras) || {};
    this.exposureStops = Number(extras.dmesh_exposure_stops || 0);
    this.material = surfaceMaterial();
    this.valueIsRadiosity = true;
    this.shaded = new THREE.Group();
    this.flat = new THREE.Group();
    this.wire = new THREE.Group();
    this.box = new THREE.Box3();
    this.innerEdges = [];
    this.boundaryEdges = [];
    const curves = {};
    gltf.scene.updateMatrixWorld(true);
    gltf.scene.traverse((o) => {
      if (o.isLineSegments && CURVES.includes(nodeName(o))) curves[nodeName(o)] = o;
      else if (o.isMesh) this.addPolygon(o);
    });
    // Triangle edges: grey, white where only one triangle of the polygon has them.
    this.lines(this.innerEdges, OVERLAY.refinement, 0);
    this.lines(this.boundaryEdges, OVERLAY.boundary, 1);
    for (const name of CURVES) {
      const c = curves[name];
      if (!c) continue;
      const pos = c.geometry.getAttribute('position');
      const index = c.geometry.getIndex();
      const xyz = [];
      const v = new THREE.Vector3();
      const n = index ? index.count : pos.count;
      for (let i = 0; i < n; ++i) {
        v.fromBufferAttribute(pos, index ? index.getX(i) : i).applyMatrix4(c.matrixWorld);
        xyz.push(v.x, v.y, v.z);
      }
      this.lines(xyz, OVERLAY[name], 2);
    }
  }

  // Adds segments (x0 y0 z0 x1 y1 z1 ...) to the mesh-edge mode.
  lines(xyz, rgb, order) {
    if (!xyz.length) return;
    const g = new LineSegmentsGeometry();
    g.setPositions(xyz);
    const l = new LineSegments2(g, lineMaterial(rgb, order));
    l.renderOrder = order;
    this.wire.add(l);
  }

  // A polygon: its visible triangles (the last dmesh_hidden_triangles of its indices are
  // covered by a coplanar polygon in contact and are not drawn, as in `dmesh view`).
  addPolygon(mesh) {
    const g = mesh.geometry;
    const pos = g.getAttribute('position');
    let value = g.getAttribute('_radiosity');
    if (!value) {
      value = g.getAttribute('color');
      this.valueIsRadiosity = false;
    }
    if (!value) return;
    const index = g.getIndex();
    const total = (index ? index.count : pos.count) / 3;
    const hidden = Number(mesh.userData.dmesh_hidden_triangles || 0);
    const visible = Math.max(0, total - hidden);
    if (visible === 0) return;
    const m = mesh.matrixWorld;
    const corner = (t, k) => (index ? index.getX(3 * t + k) : 3 * t + k);
    const world = new Float32Array(pos.count * 3);
    const v = new THREE.Vector3();
    for (let i = 0; i < pos.count; ++i) {
      v.fromBufferAttribute(pos, i).applyMatrix4(m);
      world[3 * i] = v.x;
      world[3 * i + 1] = v.y;
      world[3 * i + 2] = v.z;
      this.box.expandByPoint(v);
    }
    // Shaded: the corners' values interpolated linearly.
    const ids = new Uint32Array(visible * 3);
    for (let t = 0; t < visible; ++t)
      for (let k = 0; k < 3; ++k) ids[3 * t + k] = corner(t, k);
    const smooth = new THREE.BufferGeometry();
    smooth.setAttribute('position', new THREE.BufferAttribute(world, 3));
    smooth.setAttribute('value', new THREE.BufferAttribute(new Float32Array(value.array), 3));
    smooth.setIndex(new THREE.BufferAttribute(ids, 1));
    this.shaded.add(new THREE.Mesh(smooth, this.material));
    // Flat: every triangle the mean of its corners.
    const fp = new Float32Array(visible * 9), fv = new Float32Array(visible * 9);
    for (let t = 0; t < visible; ++t) {
      const c = [corner(t, 0), corner(t, 1), corner(t, 2)];
      for (let j = 0; j < 3; ++j) {
        const mean = (value.getComponent(c[0], j) + value.getComponent(c[1], j) +
                      value.getComponent(c[2], j)) / 3;
        for (let k = 0; k < 3; ++k) {
          fp[9 * t + 3 * k + j] = world[3 * c[k] + j];
          fv[9 * t + 3 * k + j] = mean;
        }
      }
    }
    const flat = new THREE.BufferGeometry();
    flat.setAttribute('position', new THREE.BufferAttribute(fp, 3));
    flat.setAttribute('value', new THREE.BufferAttribute(fv, 3));
    this.flat.add(new THREE.Mesh(flat, this.material));
    // Edges, keyed by their end positions (corners on the two sides of a crack are one).
    const key = (i) => world[3 * i] + ',' + world[3 * i + 1] + ',' + world[3 * i + 2];
    const local = new Map();
    for (let t = 0; t < visible; ++t)
      for (let k = 0; k < 3; ++k) {
        const a = corner(t, k), b = corner(t, (k + 1) % 3);
        let ka = key(a), kb = key(b);
        if (ka === kb) continue;
        let ia = a, ib = b;
        if (ka > kb) {
          [ka, kb] = [kb, ka];
          [ia, ib] = [ib, ia];
        }
        const e = ka + ';' + kb;
        const seen = local.get(e);
        if (seen) ++seen[0];
        else
          local.set(e, [1, world[3 * ia], world[3 * ia + 1], world[3 * ia + 2], world[3 * ib],
                        world[3 * ib + 1], world[3 * ib + 2]]);
      }
    for (const rec of local.values())
      for (let j = 1; j < 7; ++j) (rec[0] === 1 ? this.boundaryEdges : this.innerEdges).push(rec[j]);
  }

  setExposure(stops) {
    const k = this.valueIsRadiosity ? this.exposureStops + stops : stops;
    this.material.uniforms.gain.value = Math.pow(2, k) / (this.valueIsRadiosity ? Math.PI : 1);
  }
}

function nodeName(o) {
  return o.name || (o.parent ? o.parent.name : '');
}

function parseHash() {
  const state = {mode: 'shaded', exposure: 0, mesh: null, ui: true};
  for (const part of location.hash.replace(/^#/, '').split('&')) {
    const [k, v] = part.split('=').map(decodeURIComponent);
    if (k === 'mode' && MODES.includes(v)) state.mode = v;
    else if (k === 'exposure' && isFinite(Number(v))) state.exposure = Number(v);
    else if (k === 'mesh') state.mesh = v;
    else if (k === 'ui') state.ui = v !== '0';
  }
  return state;
}

async function main() {
  if (!data || !data.meshes || !data.meshes.length) throw new Error('no scene in this page');
  document.getElementById('title').textContent = data.title || '';
  if (data.title) document.title = 'dmesh viewer: ' + data.title;
  const cam = data.camera || {};
  const size = cam.size || [512, 512];
  const start = {
    eye: new THREE.Vector3(...(cam.eye || [0, 0, 1])),
    target: new THREE.Vector3(...(cam.target || [0, 0, 0])),
    up: new THREE.Vector3(...(cam.up || [0, 1, 0])),
  };

  const canvas = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({canvas, antialias: true});
  // Display-referred values in, their sRGB encoding out, as the PNGs.
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.setClearColor(0x000000, 1);
  renderer.setPixelRatio(window.devicePixelRatio || 1);

  const loader = new GLTFLoader();
  const solutions = [];
  for (const entry of data.meshes) {
    const gltf = await loader.parseAsync(decodeBase64(entry.glb), '');
    solutions.push(new Solution(entry, gltf));
  }
  const box = new THREE.Box3();
  for (const s of solutions) box.union(s.box);
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-9);

  const camera = new THREE.PerspectiveCamera(cam.fov || 40, size[0] / size[1], 1, 2);
  camera.up.copy(start.up).normalize();
  camera.position.copy(start.eye);
  camera.lookAt(start.target);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(start.target);
  controls.zoomSpeed = 1.5;
  controls.update();

  const scene = new THREE.Scene();
  const world = new THREE.Group();
  scene.add(world);

  // The controls panel.
  const panel = document.getElementById('panel');
  const legend = document.getElementById('legend');
  for (const [label, key] of LEGEND) {
    const row = document.createElement('div');
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = colour(OVERLAY[key]).getStyle();
    row.append(sw, document.createTextNode(label));
    legend.append(row);
  }
  const meshes = document.getElementById('meshes');
  if (solutions.length > 1) {
    for (const s of solutions) {
      const l = document.createElement('label');
      const r = document.createElement('input');
      r.type = 'radio';
      r.name = 'mesh';
      r.value = s.name;
      l.append(r, document.createTextNode(' ' + s.label));
      meshes.append(l);
    }
  } else {
    meshes.classList.add('hidden');
  }
  const slider = document.getElementById('exposure');
  const sliderValue = document.getElementById('exposure-value');

  let state = parseHash();
  let dirty = true;
  let readyPending = true;
  const requestRender = () => {
    dirty = true;
  };

  function apply() {
    const s = solutions.find((x) => x.name === state.mesh) || solutions[solutions.length - 1];
    state.mesh = s.name;
    world.clear();
    world.add(state.mode === 'flat' ? s.flat : s.shaded);
    if (state.mode === 'wire') world.add(s.wire);
    for (const x of solutions) x.setExposure(state.exposure);
    for (const r of document.querySelectorAll('input[name=mode]'))
      r.checked = r.value === state.mode;
    for (const r of document.querySelectorAll('input[name=mesh]')) r.checked = r.value === s.name;
    slider.value = String(state.exposure);
    sliderValue.textContent = (state.exposure >= 0 ? '+' : '') + state.exposure + ' stops';
    legend.classList.toggle('hidden', state.mode !== 'wire');
    panel.classList.toggle('hidden', !state.ui);
    layout();
    readyPending = true;
    requestRender();
  }

  function writeHash() {
    const parts = ['mode=' + state.mode];
    if (state.exposure !== 0) parts.push('exposure=' + state.exposure);
    if (solutions.length > 1) parts.push('mesh=' + encodeURIComponent(state.mesh));
    if (!state.ui) parts.push('ui=0');
    history.replaceState(null, '', '#' + parts.join('&'));
  }

  for (const r of document.querySelectorAll('input[name=mode], input[name=mesh]'))
    r.addEventListener('change', () => {
      state[r.name] = r.value;
      r.blur();  // the keys walk again
      writeHash();
      apply();
    });
  slider.addEventListener('input', () => {
    state.exposure = Number(slider.value);
    writeHash();
    apply();
  });
  slider.addEventListener('change', () => slider.blur());
  document.getElementById('reset').addEventListener('click', (e) => {
    camera.up.copy(start.up).normalize();
    camera.position.copy(start.eye);
    controls.target.copy(start.target);
    controls.update();
    e.currentTarget.blur();
    requestRender();
  });
  window.addEventListener('hashchange', () => {
    state = parseHash();
    apply();
  });

  // The canvas: the camera's aspect ratio, as large as the window allows, centred, or right of
  // the panel where the window is wide enough.
  function layout() {
    const k = Math.min(window.innerWidth / size[0], window.innerHeight / size[1]);
    const w = Math.max(1, Math.round(size[0] * k)), h = Math.max(1, Math.round(size[1] * k));
    if (canvas.width !== w * renderer.getPixelRatio() || canvas.style.width !== w + 'px')
      renderer.setSize(w, h);
    let left = Math.floor((window.innerWidth - w) / 2);
    if (state.ui) {
      const right = panel.offsetLeft + panel.offsetWidth + 8;
      if (left < right && right + w <= window.innerWidth) left = right;
    }
    canvas.style.left = left + 'px';
    canvas.style.top = Math.floor((window.innerHeight - h) / 2) + 'px';
    requestRender();
  }
  window.addEventListener('resize', layout);

  // Walking: W A S D or the arrows along the view and sideways, Q and E along the up vector.
  const keys = new Set();
  let fast = false;
  const walkKeys = {
    KeyW: [1, 0, 0], ArrowUp: [1, 0, 0], KeyS: [-1, 0, 0], ArrowDown: [-1, 0, 0],
    KeyD: [0, 1, 0], ArrowRight: [0, 1, 0], KeyA: [0, -1, 0], ArrowLeft: [0, -1, 0],
    KeyE: [0, 0, 1], KeyQ: [0, 0, -1],
  };
  window.addEventListener('keydown', (e) => {
    fast = e.shiftKey;
    if (e.target instanceof HTMLInputElement && e.code.startsWith('Arrow')) return;
    if (!(e.code in walkKeys) || e.ctrlKey || e.metaKey || e.altKey) return;
    keys.add(e.code);
    e.preventDefault();
  });
  window.addEventListener('keyup', (e) => {
    fast = e.shiftKey;
    keys.delete(e.code);
  });
  window.addEventListener('blur', () => keys.clear());
  controls.addEventListener('change', requestRender);

  let last = performance.now();
  const forward = new THREE.Vector3(), right = new THREE.Vector3(), step = new THREE.Vector3();
  function frame(now) {
    // Walking follows the time a key is held, also where frames are slow (software rendering
    // of a large mesh); a gap of more than half a second (a hidden tab) moves no further.
    const dt = Math.min(0.5, (now - last) / 1000);
    last = now;
    if (keys.size) {
      const speed = radius * 0.6 * (fast ? 4 : 1);
      camera.getWorldDirection(forward);
      right.crossVectors(forward, camera.up).normalize();
      step.set(0, 0, 0);
      for (const k of keys) {
        const [f, r, u] = walkKeys[k] || [0, 0, 0];
        step.addScaledVector(forward, f).addScaledVector(right, r);
        step.addScaledVector(camera.up, u);
      }
      if (step.lengthSq() > 0) {
        step.normalize().multiplyScalar(speed * dt);
        camera.position.add(step);
        controls.target.add(step);
        controls.update();
        dirty = true;
      }
    }
    if (dirty) {
      dirty = false;
      // Near and far planes around the scene from where the camera is now.
      const d = camera.position.distanceTo(centre);
      camera.far = d + 2 * radius;
      camera.near = Math.max(camera.far * 1e-5, Math.max(d - radius, 0) * 0.5, radius * 1e-4);
      if (camera.near >= camera.far) camera.near = camera.far * 1e-3;
      camera.updateProjectionMatrix();
      renderer.render(scene, camera);
      window.dmeshFrames = (window.dmeshFrames || 0) + 1;
      if (readyPending) {
        readyPending = false;
        const hash = location.hash;
        // The frame drawn now is on screen once the next one starts.
        requestAnimationFrame(() => {
          window.dmeshReady = hash;
        });
      }
    }
    requestAnimationFrame(frame);
  }
  apply();
  requestAnimationFrame(frame);
}

main().catch((err) => fail('cannot show the scene', err));
