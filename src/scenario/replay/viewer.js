// The 3D replay of report.html. Reads the run's replay.json (src/scenario/replay.h: the
// shapes once, then every control period's poses and forces) from the page's
// <script id="handsim-replay-data">, builds the scene with three.js, and adds its controls
// under it: play and pause, a time slider with a marker at every event (phase changes,
// contacts made and lost), speed, and the scenario's cameras as starting views for an
// orbiting camera. The build bundles this file with three.js into one script that the
// page inlines, so that the page needs nothing at view time.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const kFormat = 'handsim-replay 1';
const kPoseFloats = 7;
const kForceFloats = 13;  // point, desired, measured, in contact, normal
const kSpeeds = [0.1, 0.25, 0.5, 1, 2, 4];

function decode(base64, Type) {
  const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
  return new Type(bytes.buffer, 0, bytes.byteLength / Type.BYTES_PER_ELEMENT);
}

function element(tag, attributes = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

// A shape of the run's scene as a three.js geometry in the shape's frame (capsules and
// cylinders along local z, as render::Shape has them).
function geometry(shape) {
  const [a, b, c] = shape.size;
  switch (shape.kind) {
    case 'sphere':
      return new THREE.SphereGeometry(a, 24, 16);
    case 'capsule':
      return new THREE.CapsuleGeometry(a, b, 8, 16).rotateX(Math.PI / 2);
    case 'cylinder':
      return new THREE.CylinderGeometry(a, a, b, 32).rotateX(Math.PI / 2);
    case 'mesh': {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices, 3));
      g.setIndex(shape.triangles);
      const flat = g.toNonIndexed();
      flat.computeVertexNormals();
      return flat;
    }
    default:
      return new THREE.BoxGeometry(a, b, c);
  }
}

// An arrow whose head ends at the origin of its group, pointing along +y: set() places
// and scales it.
class Arrow {
  constructor(color, radius) {
    const material = new THREE.MeshBasicMaterial({ color });
    this.head = 4 * radius;
    this.shaft = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 12), material);
    this.cone = new THREE.Mesh(new THREE.ConeGeometry(2.2 * radius, 1, 16), material);
    this.group = new THREE.Group();
    this.group.add(this.shaft, this.cone);
    this.up = new THREE.Vector3(0, 1, 0);
    this.direction = new THREE.Vector3();
  }

  // From tip - vector to tip (world frame, m).
  set(tip, vector) {
    const length = vector.length();
    if (!(length > 1e-6)) {
      this.group.visible = false;
      return;
    }
    this.group.visible = true;
    const head = Math.min(1.4 * this.head, 0.4 * length);
    this.direction.copy(vector).divideScalar(length);
    this.group.position.copy(tip).addScaledVector(this.direction, -length);
    this.group.quaternion.setFromUnitVectors(this.up, this.direction);
    this.shaft.scale.set(1, length - head, 1);
    this.shaft.position.set(0, 0.5 * (length - head), 0);
    this.cone.scale.set(1, head, 1);
    this.cone.position.set(0, length - 0.5 * head, 0);
  }
}

// A colour of the data as CSS: #rrggbb only, else grey.
function css(hex) {
  return /^#[0-9a-fA-F]{6}$/.test(hex) ? hex : '#888888';
}

function darker(hex) {
  return new THREE.Color(hex).multiplyScalar(0.55);
}

// Where the phase changes and where each finger's contact is made or lost.
function eventsOf(data, times, phase, forces) {
  const events = [];
  const fingers = data.fingers.length;
  for (let i = 0; i < times.length; ++i) {
    if (i === 0 || phase[i] !== phase[i - 1])
      events.push({ t: times[i], label: data.phases[phase[i]], kind: 'phase', color: '#666666' });
    for (let f = 0; f < fingers; ++f) {
      const now = forces[(i * fingers + f) * kForceFloats + 9] > 0.5;
      const before = i > 0 && forces[((i - 1) * fingers + f) * kForceFloats + 9] > 0.5;
      if (now !== before && (i > 0 || now))
        events.push({
          t: times[i],
          label: `${data.fingers[f].name} contact ${now ? 'made' : 'lost'}`,
          kind: now ? 'made' : 'lost',
          color: css(data.fingers[f].color),
        });
    }
  }
  return events;
}

function webglAvailable() {
  try {
    const c = document.createElement('canvas');
    return !!(c.getContext('webgl2') || c.getContext('webgl'));
  } catch (e) {
    return false;
  }
}

// The renderer (width x height, in `root`), the scene of every shape, and the overlay
// drawn over it: each finger's desired and measured force arrows and its friction cone.
function buildScene(root, data, width, height) {
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  renderer.setClearColor(0xffffff);
  renderer.autoClear = false;
  root.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a90, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(0.4, -0.6, 1.0);
  scene.add(sun);
  // Arrows are drawn over everything but the object, as in the frames: a second pass
  // with the object's depth only.
  const overlay = new THREE.Scene();
  const meshes = data.shapes.map((shape, k) => {
    const g = geometry(shape);
    const m = new THREE.Mesh(
      g, new THREE.MeshLambertMaterial({ color: shape.color, flatShading: shape.kind === 'mesh' }));
    m.matrixAutoUpdate = false;
    scene.add(m);
    if (k === data.object) {
      const depth = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ colorWrite: false }));
      depth.matrixAutoUpdate = false;
      overlay.add(depth);
      m.userData.depth = depth;
    }
    return m;
  });
  const arrows = data.fingers.map((finger) => {
    const desired = new Arrow(new THREE.Color(finger.color), 0.0011);
    const measured = new Arrow(darker(finger.color), 0.0006);
    overlay.add(desired.group, measured.group);
    return { desired, measured };
  });
  // Each contact's friction cone (the object's friction), apex at the contact, opening
  // outward: a force is within friction where its arrow lies inside its cone.
  const coneLength = data.cone_length;
  const coneRadius = coneLength * (data.friction > 0 ? data.friction : 0);
  const coneGeometry = new THREE.ConeGeometry(coneRadius, coneLength, 32, 1, true)
    .rotateX(Math.PI).translate(0, coneLength / 2, 0);
  const cones = data.fingers.map((finger) => {
    const m = new THREE.Mesh(coneGeometry, new THREE.MeshBasicMaterial({
      color: finger.color, transparent: true, opacity: 0.35, side: THREE.DoubleSide,
      depthWrite: false }));
    m.visible = false;
    overlay.add(m);
    return m;
  });

  return { renderer, scene, overlay, meshes, arrows, cones };
}

// The bar under the canvas (play, the time slider over the events' marks, the readout,
// speed, camera, cones) and the key of the fingers' colours and the arrows' scale.
function buildControls(data, times, cameras, events) {
  const periods = data.periods;
  const bar = element('div', { class: 'replay-controls' });
  const play = element('button', { type: 'button', id: 'replay-play' }, 'Play');
  const t0 = times[0], t1 = times[periods - 1];
  const slider = element('input', {
    type: 'range', id: 'replay-time', min: String(t0), max: String(t1),
    step: String(data.period_s), value: String(t0), 'aria-label': 'simulated time' });
  const readout = element('span', { class: 'replay-time', id: 'replay-readout' });
  const speed = element('select', { id: 'replay-speed', 'aria-label': 'speed' });
  for (const s of kSpeeds) {
    const o = element('option', { value: String(s) }, `${s}x`);
    if (s === 1) o.selected = true;
    speed.appendChild(o);
  }
  const coneBox = element('input', { type: 'checkbox', id: 'replay-cones' });
  const coneLabel = element('label', { for: 'replay-cones', title: 'friction cones' }, ' cones');
  coneLabel.prepend(coneBox);
  const viewSelect = element('select', { id: 'replay-view', 'aria-label': 'camera' });
  cameras.forEach((c, k) => viewSelect.appendChild(element('option', { value: String(k) }, c.name)));
  const timeline = element('div', { class: 'replay-timeline' });
  const track = element('div', { class: 'replay-events', id: 'replay-events' });
  timeline.append(slider, track);
  bar.append(play, timeline, readout, speed, viewSelect, coneLabel);
  // The key: each finger's colour, desired (thick) against measured (thin, darker), and
  // the arrows' scale.
  const key = element('div', { class: 'replay-key' });
  for (const f of data.fingers) {
    const swatch = element('span', { class: 'swatch', style: `background: ${css(f.color)}` });
    const item = element('span', {}, ` ${f.name}`);
    item.prepend(swatch);
    key.append(item);
  }
  key.append(element('span', {}, `thick: desired, thin: measured force; 1 cm of arrow = ${
    (0.01 / data.arrow_scale).toPrecision(2)} N`));
  for (const e of events) {
    const at = t1 > t0 ? (e.t - t0) / (t1 - t0) : 0;
    const label = `t = ${e.t.toFixed(2)} s: ${e.label}`;
    const m = element('button', {
      type: 'button', class: `replay-event ${e.kind}`, title: label, 'aria-label': label,
      style: `left: ${(100 * at).toFixed(3)}%; background: ${e.color}` });
    m.dataset.t = String(e.t);
    track.appendChild(m);
  }

  return { bar, key, play, slider, readout, speed, coneBox, viewSelect, track, t0, t1 };
}

// place(i, withCones): the scene at period i, every shape at its pose and each finger's
// arrows (and, `withCones`, its cone) at its contact.
function placer(data, poses, forces, meshes, arrows, cones) {
  const shapes = data.shapes.length;
  const fingers = data.fingers.length;
  const tip = new THREE.Vector3(), vector = new THREE.Vector3(), up = new THREE.Vector3(0, 1, 0);
  return (i, withCones) => {
    const base = i * shapes * kPoseFloats;
    for (let k = 0; k < shapes; ++k) {
      const o = base + k * kPoseFloats;
      const m = meshes[k];
      m.position.set(poses[o], poses[o + 1], poses[o + 2]);
      m.quaternion.set(poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]);
      m.updateMatrix();
      if (m.userData.depth) m.userData.depth.matrix.copy(m.matrix);
    }
    for (let f = 0; f < fingers; ++f) {
      const o = (i * fingers + f) * kForceFloats;
      const inContact = forces[o + 9] > 0.5;
      tip.set(forces[o], forces[o + 1], forces[o + 2]);
      vector.set(forces[o + 3], forces[o + 4], forces[o + 5]).multiplyScalar(data.arrow_scale);
      arrows[f].desired.set(tip, inContact && Number.isFinite(vector.x) ? vector : vector.set(0, 0, 0));
      vector.set(forces[o + 6], forces[o + 7], forces[o + 8]).multiplyScalar(data.arrow_scale);
      arrows[f].measured.set(tip, inContact ? vector : vector.set(0, 0, 0));
      vector.set(-forces[o + 10], -forces[o + 11], -forces[o + 12]);
      const cone = cones[f];
      cone.visible = withCones && inContact && vector.length() > 0.5;
      if (cone.visible) {
        cone.position.copy(tip);
        cone.quaternion.setFromUnitVectors(up, vector.normalize());
      }
    }
  };
}

function start(root, data) {
  const times = decode(data.t, Float64Array);
  const phase = decode(data.phase, Uint8Array);
  const poses = decode(data.poses, Float32Array);
  const forces = decode(data.forces, Float32Array);
  const periods = data.periods;
  const shapes = data.shapes.length;
  const fingers = data.fingers.length;
  if (periods === 0) {
    root.textContent = 'The run ended before its first control period: nothing to replay.';
    return;
  }
  if (times.length !== periods ||
      poses.length !== periods * shapes * kPoseFloats ||
      forces.length !== periods * fingers * kForceFloats)
    throw new Error('replay data: arrays do not match its counts');

  const width = root.clientWidth || 720;
  const height = Math.round(width * 0.62);
  const { renderer, scene, overlay, meshes, arrows, cones } =
    buildScene(root, data, width, height);

  const cameras = data.cameras.length > 0 ? data.cameras : [
    { name: 'main', position: [0.2, -0.24, 0.17], target: [0, 0, 0.075], fov_deg: 32 }];
  const camera = new THREE.PerspectiveCamera(cameras[0].fov_deg, width / height, 0.005, 20);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  function view(c) {
    camera.fov = c.fov_deg;
    camera.position.fromArray(c.position);
    controls.target.fromArray(c.target);
    camera.updateProjectionMatrix();
    controls.update();
  }
  view(cameras[0]);

  const events = eventsOf(data, times, phase, forces);
  const { bar, key, play, slider, readout, speed, coneBox, viewSelect, track, t0, t1 } =
    buildControls(data, times, cameras, events);
  root.append(bar, key);

  // ---- State ----
  let t = t0, index = 0, playing = false, last = 0, pending = false;
  const place = placer(data, poses, forces, meshes, arrows, cones);
  // While playing: ms between frames, each frame's own work, and the periods shown and
  // passed over (a frame that comes later than the next period's time skips it).
  const frameTimes = [];
  const workTimes = [];
  const periodsPlayed = { shown: 0, skipped: 0 };

  function indexAt(time) {
    // The last period that ended at or before `time`.
    let lo = 0, hi = periods - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= time + 1e-9) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function show(i) {
    index = i;
    place(i, coneBox.checked);
    slider.value = String(t);
    readout.textContent = `t = ${times[i].toFixed(2)} s  ${data.phases[phase[i]]}`;
  }


  function draw() {
    renderer.clear();
    renderer.render(scene, camera);
    renderer.clearDepth();
    renderer.render(overlay, camera);
  }

  function seek(time) {
    t = Math.min(Math.max(time, t0), t1);
    show(indexAt(t));
    draw();
  }

  function frame(now) {
    pending = false;
    const w0 = performance.now();
    if (playing) {
      if (last > 0) {
        frameTimes.push(now - last);
        t += ((now - last) / 1000) * Number(speed.value);
      }
      last = now;
      if (t >= t1) {
        t = t1;
        setPlaying(false);
      }
      const before = index;
      show(indexAt(t));
      if (index > before) {
        periodsPlayed.shown += 1;
        periodsPlayed.skipped += index - before - 1;
      }
    }
    draw();
    if (playing) {
      workTimes.push(performance.now() - w0);
      request();
    }
  }

  function request() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(frame);
    }
  }

  function setPlaying(on) {
    if (on && t >= t1) t = t0;
    playing = on;
    last = 0;
    play.textContent = on ? 'Pause' : 'Play';
    if (on) request();
  }

  play.addEventListener('click', () => setPlaying(!playing));
  slider.addEventListener('input', () => seek(Number(slider.value)));
  coneBox.addEventListener('change', () => seek(t));
  viewSelect.addEventListener('change', () => {
    view(cameras[Number(viewSelect.value)]);
    request();
  });
  track.addEventListener('click', (e) => {
    if (e.target.dataset && e.target.dataset.t) seek(Number(e.target.dataset.t));
  });
  controls.addEventListener('change', request);
  // The canvas follows the page's width.
  new ResizeObserver(() => {
    const w = root.clientWidth;
    if (w > 0 && Math.abs(w - renderer.domElement.clientWidth) > 1) {
      renderer.setSize(w, Math.round(w * 0.62));
      camera.aspect = w / Math.round(w * 0.62);
      camera.updateProjectionMatrix();
      request();
    }
  }).observe(root);
  root.tabIndex = 0;
  root.addEventListener('keydown', (e) => {
    if (e.key === ' ') setPlaying(!playing);
    else if (e.key === 'ArrowRight') seek(times[Math.min(index + 1, periods - 1)]);
    else if (e.key === 'ArrowLeft') seek(times[Math.max(index - 1, 0)]);
    else return;
    e.preventDefault();
  });
  seek(t0);

  // What the browser test reads: the shown period, the object's pose in the scene, the
  // camera, and the frame times while playing.
  window.handsimReplay = {
    seek,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    state: () => {
      const object = meshes[data.object];
      return {
        t, index, playing, periodT: times[index],
        objectPosition: object.position.toArray(),
        objectQuaternion: object.quaternion.toArray(),
        events: events.length,
      };
    },
    // The canvas in page coordinates (CSS pixels from the document's top-left corner).
    canvasRect: () => {
      const r = renderer.domElement.getBoundingClientRect();
      return [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height];
    },
    frameTimes, workTimes, periodsPlayed,
  };
}

const root = document.getElementById('replay');
const script = document.getElementById('handsim-replay-data');
if (root && script) {
  try {
    const data = JSON.parse(script.textContent);
    if (data.format !== kFormat)
      root.textContent = `This replay is in a format this page does not read (${data.format}).`;
    else if (!webglAvailable())
      root.textContent = 'The 3D replay needs WebGL, which this browser does not offer.';
    else start(root, data);
  } catch (e) {
    root.textContent = `The 3D replay could not start: ${e.message}`;
    throw e;
  }
}
