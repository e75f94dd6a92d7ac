// The excitation preview's 3D view: the robot's collision shapes posed at
// each embedded row by forward kinematics (placement * motion * link_offset
// per joint, as RobotModel composes them), with play, pause, a time slider,
// speed, orbit and zoom; the floor and the box; the closest body pair and
// its distance; link names on hover. esbuild bundles it with three.js at
// build time (reports/CMakeLists.txt) and the page inlines the bundle.
//
// The page's hash drives it for tests and screenshots:
//   #t=1.5         paused at that time;
//   #poses=a,b,c   each link's world matrix at those times, read from the
//                  scene graph, written into #scene-readback as JSON, with
//                  the name the tooltip shows when the pointer moves onto
//                  each shape's centre (a real pointermove event);
//   &scene-only    the view alone, filling the window.
import * as THREE from 'three';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('data').textContent);
const view = data.scene;
const container = document.getElementById('scene');
const hash = new URLSearchParams(location.hash.slice(1));
if (hash.has('scene-only')) document.body.classList.add('scene-only');

const matrix = elements => new THREE.Matrix4().fromArray(elements);
const placements = view.joints.map(j => matrix(j.placement));
const linkOffsets = view.joints.map(j => matrix(j.link_offset));
const axes = view.joints.map(j => new THREE.Vector3(...j.axis).normalize());

// Link i in its parent's frame at joint variable q.
function jointTransform(i, q, out) {
  const joint = view.joints[i];
  const value = q + joint.offset;
  const motion = joint.prismatic
      ? new THREE.Matrix4().makeTranslation(
            axes[i].clone().multiplyScalar(value))
      : new THREE.Matrix4().makeRotationAxis(axes[i], value);
  return out.copy(placements[i]).multiply(motion).multiply(linkOffsets[i]);
}

// The rows: the times and each joint's q, as the plots draw them.
const times = data.t;
const rows = times.length;
function rowAt(t) {  // the last row at or before t (binary search)
  let lo = 0, hi = rows - 1;
  if (t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}
// q at time t, linear between rows (exact at a row's time).
function jointsAt(t) {
  const k = rowAt(t);
  const next = Math.min(k + 1, rows - 1);
  const span = times[next] - times[k];
  const u = span > 0 ? Math.min(Math.max((t - times[k]) / span, 0), 1) : 0;
  return data.joints.map(j => (u === 0 ? j.q[k] : j.q[k] + u * (j.q[next] - j.q[k])));
}

function setUp() {
  THREE.Object3D.DEFAULT_UP.set(0, 0, 1);  // the robot's world is z up
  const renderer = new THREE.WebGLRenderer(
      {antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const canvasHost = document.getElementById('scene-canvas');
  const size = () => [canvasHost.clientWidth || 800, canvasHost.clientHeight || 480];
  renderer.setSize(...size());
  renderer.setClearColor(0xf4f6f8);
  canvasHost.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(2, -3, 4);
  scene.add(sun);

  // The kinematic tree: base, then each link in its parent's group, their
  // matrices set from the joints (three composes the world matrices).
  const base = new THREE.Group();
  base.matrixAutoUpdate = false;
  base.matrix.copy(matrix(view.base));
  scene.add(base);
  const links = view.joints.map(() => {
    const g = new THREE.Group();
    g.matrixAutoUpdate = false;
    return g;
  });
  view.joints.forEach((j, i) => (j.parent < 0 ? base : links[j.parent]).add(links[i]));
  const body = b => (b === 0 ? base : links[b - 1]);

  const palette = [0x8c9bab, 0x4e79a7, 0xf28e2b, 0x59a14f, 0xb07aa1, 0x76b7b2,
                   0xedc948, 0xff9da7, 0x9c755f, 0xbab0ac];
  const materials = view.bodies.map((_, b) => new THREE.MeshStandardMaterial({
    color: palette[b % palette.length], roughness: 0.65, metalness: 0.05,
    flatShading: true, side: THREE.DoubleSide}));
  const shapes = [];
  for (const s of view.shapes) {
    let mesh;
    if (s.capsule) {
      const a = new THREE.Vector3(...s.capsule.a);
      const b = new THREE.Vector3(...s.capsule.b);
      const length = a.distanceTo(b);
      mesh = new THREE.Mesh(
          new THREE.CapsuleGeometry(s.capsule.radius, length, 8, 20),
          materials[s.body]);
      mesh.position.copy(a).add(b).multiplyScalar(0.5);
      if (length > 0) {
        mesh.quaternion.setFromUnitVectors(
            new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
      }
      mesh.userData.kind = 'capsule';
    } else {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position',
                     new THREE.Float32BufferAttribute(s.hull.vertices, 3));
      g.setIndex(s.hull.triangles);
      g.computeVertexNormals();
      mesh = new THREE.Mesh(g, materials[s.body]);
      mesh.userData.kind = 'hull';
    }
    mesh.userData.body = s.body;
    body(s.body).add(mesh);
    shapes.push(mesh);
  }
  if (view.missing_shapes) {
    document.getElementById('scene-missing').textContent =
        'Shapes missing: ' + view.missing_shapes;
  }
  // The flange's frame.
  const flange = new THREE.AxesHelper(0.08);
  flange.matrixAutoUpdate = false;
  flange.matrix.copy(matrix(view.tool));
  (links.length ? links[links.length - 1] : base).add(flange);

  // A stick from each link's parent origin to its own: the arm even
  // without collision shapes.
  const sticks = new THREE.BufferGeometry();
  sticks.setAttribute('position', new THREE.Float32BufferAttribute(
      new Float32Array(6 * links.length), 3));
  scene.add(new THREE.LineSegments(
      sticks, new THREE.LineBasicMaterial({color: 0x222222})));

  // The flange's path, the floor and the box.
  const f = data.flange;
  const path = new THREE.BufferGeometry().setFromPoints(
      f.x.map((x, k) => new THREE.Vector3(x, f.y[k], f.z[k])));
  scene.add(new THREE.Line(path, new THREE.LineBasicMaterial({color: 0x1f77b4})));
  path.computeBoundingBox();
  if (data.box) {
    scene.add(new THREE.Box3Helper(new THREE.Box3(
        new THREE.Vector3(...data.box.min), new THREE.Vector3(...data.box.max)),
        0xd62728));
  }

  // The closest pair: its two bodies tinted, a line between the capsules'
  // nearest surface points.
  const closest = view.closest;
  const gap = new THREE.BufferGeometry();
  gap.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(6), 3));
  const gapLine = new THREE.Line(gap, new THREE.LineBasicMaterial({color: 0xd62728}));
  gapLine.visible = false;
  scene.add(gapLine);

  const label = document.getElementById('scene-closest');
  const clock = document.getElementById('scene-time');
  const slider = document.getElementById('scene-slider');
  slider.min = times[0];
  slider.max = times[rows - 1];
  slider.step = 'any';

  let now = times[0];
  let tinted = [];
  function pose(t) {
    now = Math.min(Math.max(t, times[0]), times[rows - 1]);
    const q = jointsAt(now);
    const m = new THREE.Matrix4();
    links.forEach((g, i) => g.matrix.copy(jointTransform(i, q[i], m)));
    scene.updateMatrixWorld(true);
    const p = sticks.attributes.position;
    const origin = new THREE.Vector3();
    links.forEach((g, i) => {
      const parent = view.joints[i].parent < 0 ? base : links[view.joints[i].parent];
      origin.setFromMatrixPosition(parent.matrixWorld);
      p.setXYZ(2 * i, origin.x, origin.y, origin.z);
      origin.setFromMatrixPosition(g.matrixWorld);
      p.setXYZ(2 * i + 1, origin.x, origin.y, origin.z);
    });
    p.needsUpdate = true;
    for (const b of tinted) materials[b].emissive.setHex(0x000000);
    tinted = [];
    if (closest) {
      const k = rowAt(now);
      const pair = closest.pair[k];
      if (pair >= 0) {
        const [a, b] = closest.pairs[pair];
        tinted = [a, b];
        for (const c of tinted) materials[c].emissive.setHex(0x661010);
        const g = gap.attributes.position;
        g.setXYZ(0, ...closest.on_a.slice(3 * k, 3 * k + 3));
        g.setXYZ(1, ...closest.on_b.slice(3 * k, 3 * k + 3));
        g.needsUpdate = true;
        gapLine.visible = true;
        label.textContent = 'closest: ' + view.bodies[a] + ' to ' +
            view.bodies[b] + ', ' + (closest.distance[k] * 1000).toFixed(1) +
            ' mm (capsules)';
        label.dataset.pair = a + ',' + b;
      }
    }
    slider.value = now;
    clock.textContent = 't = ' + now.toFixed(3) + ' s';
  }

  const camera = new THREE.PerspectiveCamera(40, size()[0] / size()[1], 0.01, 100);
  pose(times[0]);
  const extent = new THREE.Box3().setFromObject(base).union(path.boundingBox);
  const centre = extent.getCenter(new THREE.Vector3());
  const radius = Math.max(extent.getSize(new THREE.Vector3()).length() / 2, 0.2);
  camera.position.copy(centre).add(new THREE.Vector3(1.5, -2.0, 1.1).multiplyScalar(radius * 0.85));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  if (data.floor !== undefined) {
    const grid = new THREE.GridHelper(4 * radius, 20, 0x8899aa, 0xc8d0d8);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(centre.x, centre.y, data.floor);
    scene.add(grid);
  }

  let dirty = true;
  const render = () => { renderer.render(scene, camera); dirty = false; };
  controls.addEventListener('change', () => { dirty = true; });

  // Link names on hover.
  const tip = document.getElementById('scene-hover');
  const ray = new THREE.Raycaster();
  renderer.domElement.addEventListener('pointermove', e => {
    const r = renderer.domElement.getBoundingClientRect();
    ray.setFromCamera(new THREE.Vector2(
        (e.clientX - r.left) / r.width * 2 - 1,
        -(e.clientY - r.top) / r.height * 2 + 1), camera);
    const hit = ray.intersectObjects(shapes, false)[0];
    tip.style.display = hit ? 'block' : 'none';
    if (hit) {
      tip.textContent = view.bodies[hit.object.userData.body];
      tip.style.left = (e.clientX - r.left + 12) + 'px';
      tip.style.top = (e.clientY - r.top + 12) + 'px';
    }
  });

  // Playback.
  const button = document.getElementById('scene-play');
  const speed = document.getElementById('scene-speed');
  let playing = !hash.has('t') && !hash.has('poses');
  const showPlaying = () => { button.textContent = playing ? 'pause' : 'play'; };
  button.addEventListener('click', () => { playing = !playing; showPlaying(); });
  slider.addEventListener('input', () => { pose(Number(slider.value)); dirty = true; });
  showPlaying();
  let last = null;
  function frame(ms) {
    if (playing) {
      if (last !== null) {
        let t = now + (ms - last) / 1000 * Number(speed.value);
        if (t > times[rows - 1]) t = times[0];
        pose(t);
        dirty = true;
      }
      last = ms;
    } else {
      last = null;
    }
    if (dirty) render();
    requestAnimationFrame(frame);
  }
  window.addEventListener('resize', () => {
    renderer.setSize(...size());
    camera.aspect = size()[0] / size()[1];
    camera.updateProjectionMatrix();
    dirty = true;
  });

  if (hash.has('poses')) {
    const readback = {
      shapes: shapes.map(m => ({body: m.userData.body, kind: m.userData.kind})),
      poses: hash.get('poses').split(',').map(Number).map(t => {
        pose(t);
        return {t: now, links: links.map(g => g.matrixWorld.elements.slice()),
                closest: label.dataset.pair || ''};
      }),
    };
    // Hover each shape's centre, as seen from the camera, and read the
    // tooltip.
    const box = renderer.domElement.getBoundingClientRect();
    readback.hover = shapes.map(m => {
      const centre = new THREE.Box3().setFromObject(m).getCenter(new THREE.Vector3());
      const ndc = centre.project(camera);
      renderer.domElement.dispatchEvent(new PointerEvent('pointermove', {
        clientX: box.left + (ndc.x + 1) / 2 * box.width,
        clientY: box.top + (1 - ndc.y) / 2 * box.height}));
      return {body: m.userData.body,
              shown: tip.style.display === 'block' ? tip.textContent : ''};
    });
    document.getElementById('scene-readback').textContent = JSON.stringify(readback);
  }
  pose(hash.has('t') ? Number(hash.get('t')) : times[0]);
  render();
  document.body.dataset.firstFrameMs = performance.now().toFixed(1);
  document.body.dataset.scene = 'drawn';
  requestAnimationFrame(frame);
}

try {
  setUp();
} catch (e) {
  container.textContent = '3D view unavailable: ' + e.message;
  document.body.dataset.scene = 'failed: ' + e.message;
}
