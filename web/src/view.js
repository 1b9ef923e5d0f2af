// The 3-D view: renderer, camera and orbit controls, floor grid and axes, the scene's
// obstacles and targets, the robot (body.js), the hand trace and markers, picking, and the
// transform gizmo for editing obstacles. Renders on demand (requestAnimationFrame when dirty).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import { CSS2DRenderer, CSS2DObject } from 'three/examples/jsm/renderers/CSS2DRenderer.js';
import { Body } from './body.js';

const OBSTACLE = 0x9ea4aa;
const SELECTED = 0x4f8fe0;
const TRACE_MAX = 50000;

function label(text, className = 'label') {
  const div = document.createElement('div');
  div.className = className;
  div.textContent = text;
  return new CSS2DObject(div);
}

function disposeTree(object) {
  object.traverse((o) => {
    o.geometry?.dispose();
    if (o.material) o.material.dispose();
    if (o.element) o.element.remove();
  });
}

export function obstacleMatrix(o) {
  const p = o.position || [0, 0, 0];
  const r = o.rotation || [1, 0, 0, 0, 1, 0, 0, 0, 1];
  return new THREE.Matrix4().set(r[0], r[1], r[2], p[0], r[3], r[4], r[5], p[1], r[6], r[7], r[8], p[2], 0, 0, 0, 1);
}

function obstacleGeometry(o) {
  if (o.kind === 'box') return new THREE.BoxGeometry(...o.size);
  if (o.kind === 'sphere') return new THREE.SphereGeometry(o.radius, 24, 16);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(o.vertices || [], 3));
  g.setIndex(o.triangles || []);
  g.computeVertexNormals();
  return g;
}

/** Whether WebGL runs in software (SwiftShader, llvmpipe): then no antialiasing, which
 *  would double the cost of every frame. */
function softwareGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2') || document.createElement('canvas').getContext('webgl');
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|softpipe|software/i.test(String(name));
  } catch {
    return false;
  }
}

export class View {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: !softwareGL() });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0xf3f4f6);
    this.renderer.autoClear = false;
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.domElement.className = 'labels';
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.4, -2.0, 1.8);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.2, 0, 0.9);
    this.controls.addEventListener('change', () => this.invalidate());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f96, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(2, -1.5, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 40, 0x9099a3, 0xc9ced4); // 10 cm cells
    grid.rotation.x = Math.PI / 2; // into the floor plane z = 0
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.25));
    this.makeGizmo();

    this.content = new THREE.Group(); // obstacles and targets
    this.scene.add(this.content);
    this.overlay = new THREE.Group(); // trace, stall, via-points, handle
    this.scene.add(this.overlay);
    this.trace = this.makeTrace(0x1e6fd9, TRACE_MAX);
    this.stallMarker = new THREE.Mesh(new THREE.OctahedronGeometry(0.015),
      new THREE.MeshBasicMaterial({ color: 0xff6d00, depthTest: false, transparent: true, opacity: 0.9 }));
    this.stallMarker.renderOrder = 9; // seen through the hand and the walls
    this.stallMarker.visible = false;
    this.stallLabel = label('stall', 'label stall');
    this.stallLabel.position.set(0, 0, -0.04); // below the hand, not over it
    this.stallMarker.add(this.stallLabel);
    this.overlay.add(this.stallMarker);
    this.viaGroup = new THREE.Group();
    this.overlay.add(this.viaGroup);
    // the line of sight to each look target and the acceptable visibility cone around the gaze
    this.sight = new THREE.Group();
    this.sight.visible = false;
    this.overlay.add(this.sight);
    this.handle = new THREE.Mesh(new THREE.SphereGeometry(0.03, 20, 14),
      new THREE.MeshBasicMaterial({ color: 0xffc400, transparent: true, opacity: 0.55, depthTest: false }));
    this.handle.renderOrder = 10;
    this.handle.visible = false;
    this.overlay.add(this.handle);

    this.transform = new TransformControls(this.camera, this.renderer.domElement);
    this.transform.setSize(0.8);
    this.transform.addEventListener('change', () => this.invalidate());
    this.transform.addEventListener('dragging-changed', (e) => { this.controls.enabled = !e.value; });
    this.scene.add(this.transform.getHelper());

    this.obstacles = new Map(); // name -> {mesh, data}
    this.body = null;
    this.selected = null;
    this.afterRender = []; // callbacks run once after the next rendered frame
    this.dirty = true;
    this.hold = true; // no frames until the page has its scene and posture (each costs in software GL)
    window.addEventListener('resize', () => this.resize());
    this.resize();
    const loop = () => {
      requestAnimationFrame(loop);
      if (!this.dirty || this.hold) return;
      this.dirty = false;
      this.render();
      const callbacks = this.afterRender;
      this.afterRender = [];
      for (const f of callbacks) f(performance.now());
    };
    requestAnimationFrame(loop);
  }

  invalidate() { this.dirty = true; }

  /** Resolves after the next rendered frame, with its time. A hidden tab gets no animation
   *  frames: it renders at once. */
  nextFrame() {
    this.hold = false;
    if (document.visibilityState === 'hidden') {
      this.render();
      return Promise.resolve(performance.now());
    }
    this.invalidate();
    return new Promise((resolve) => this.afterRender.push(resolve));
  }

  resize() {
    const w = this.container.clientWidth || 1;
    const h = this.container.clientHeight || 1;
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  render() {
    const r = this.renderer;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    r.setViewport(0, 0, w, h);
    r.setScissorTest(false);
    r.clear();
    r.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    // the axes hint: a small gizmo turning with the camera, bottom left
    const s = 90;
    this.gizmoCamera.position.set(0, 0, 3).applyQuaternion(this.camera.quaternion);
    this.gizmoCamera.quaternion.copy(this.camera.quaternion);
    r.setViewport(8, 8, s, s);
    r.setScissor(8, 8, s, s);
    r.setScissorTest(true);
    r.clearDepth();
    r.render(this.gizmoScene, this.gizmoCamera);
    r.setScissorTest(false);
  }

  makeGizmo() {
    this.gizmoScene = new THREE.Scene();
    this.gizmoCamera = new THREE.OrthographicCamera(-1.5, 1.5, 1.5, -1.5, 0.1, 10);
    const axes = [[1, 0, 0, 0xe53935, 'x'], [0, 1, 0, 0x43a047, 'y'], [0, 0, 1, 0x1e88e5, 'z']];
    for (const [x, y, z, colour, name] of axes) {
      const dir = new THREE.Vector3(x, y, z);
      this.gizmoScene.add(new THREE.ArrowHelper(dir, new THREE.Vector3(), 1, colour, 0.3, 0.15));
      const canvas = document.createElement('canvas');
      canvas.width = canvas.height = 64;
      const ctx = canvas.getContext('2d');
      ctx.fillStyle = `#${colour.toString(16).padStart(6, '0')}`;
      ctx.font = 'bold 48px sans-serif';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      ctx.fillText(name, 32, 34);
      const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas) }));
      sprite.position.copy(dir.multiplyScalar(1.3));
      sprite.scale.setScalar(0.5);
      this.gizmoScene.add(sprite);
    }
  }

  makeTrace(colour, max) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(max * 3), 3));
    geometry.setDrawRange(0, 0);
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
    line.frustumCulled = false;
    line.userData.count = 0;
    this.overlay.add(line);
    return line;
  }

  setTrace(line, points) {
    const attribute = line.geometry.attributes.position;
    const n = Math.min(points.length, TRACE_MAX);
    for (let i = 0; i < n; i++) attribute.setXYZ(i, points[i][0], points[i][1], points[i][2]);
    line.userData.count = n;
    line.geometry.setDrawRange(0, n);
    attribute.needsUpdate = true;
    this.invalidate();
  }

  addTracePoint(line, p) {
    const n = line.userData.count;
    if (n >= TRACE_MAX) return;
    line.geometry.attributes.position.setXYZ(n, p[0], p[1], p[2]);
    line.userData.count = n + 1;
    line.geometry.setDrawRange(0, n + 1);
    line.geometry.attributes.position.needsUpdate = true;
    this.invalidate();
  }

  /** Builds (or rebuilds) obstacles, targets and, when the robot changed, the body. */
  setScene(scene) {
    const selected = this.selected;
    this.select(null);
    for (const child of [...this.content.children]) {
      this.content.remove(child);
      disposeTree(child);
    }
    this.obstacles.clear();
    this.transparent = this.transparent ?? false;
    for (const o of scene.obstacles || []) {
      const material = new THREE.MeshLambertMaterial({ color: OBSTACLE, side: THREE.DoubleSide });
      const mesh = new THREE.Mesh(obstacleGeometry(o), material);
      mesh.name = o.name;
      mesh.matrix.copy(obstacleMatrix(o));
      mesh.matrix.decompose(mesh.position, mesh.quaternion, mesh.scale);
      if ((o.triangles?.length || 0) < 3 * 50000) { // outlines, except on large CAD meshes
        mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry, 30),
          new THREE.LineBasicMaterial({ color: 0x5f666d, transparent: true, opacity: 0.5 })));
      }
      this.content.add(mesh);
      this.obstacles.set(o.name, { mesh, data: o });
    }
    this.setTransparent(this.transparent);
    this.targets = new Map(); // 'target:<task>' -> {mesh (the group), pick, data}
    for (const t of scene.targets || []) {
      const group = new THREE.Group();
      group.position.set(...t.point);
      const colour = t.kind === 'look' ? 0x8e24aa : 0xd81b60;
      group.add(new THREE.Mesh(new THREE.SphereGeometry(0.008, 16, 12), new THREE.MeshBasicMaterial({ color: colour })));
      const tolerance = new THREE.Mesh(new THREE.SphereGeometry(Math.max(t.tolerance || 0, 0.004), 24, 16),
        new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.22, depthWrite: false }));
      group.add(tolerance);
      const tag = label(`${t.name || 'target'}${t.kind === 'look' ? ' (look)' : ''}`, 'label target');
      tag.position.set(0, 0, 0.03);
      group.add(tag);
      this.content.add(group);
      // the one target of a scenario with a top-level `target` can be moved (web/API.md)
      const key = `target:${t.task}`;
      this.targets.set(key, { mesh: group, pick: tolerance, data: { ...t, kind: 'target', editable: !!scene.target_editable, name: key } });
    }
    const robotKey = JSON.stringify(scene.robot?.links);
    if (scene.robot && robotKey !== this.robotKey) {
      if (this.body) {
        this.scene.remove(this.body.group);
        this.body.dispose();
      }
      this.body = new Body(scene.robot);
      this.scene.add(this.body.group);
      this.robotKey = robotKey;
    }
    if (selected && this.entry(selected)) this.select(selected);
    this.invalidate();
  }

  setTransparent(on) {
    this.transparent = on;
    for (const { mesh } of this.obstacles.values()) {
      mesh.material.transparent = on;
      mesh.material.opacity = on ? 0.35 : 1;
      mesh.material.depthWrite = !on;
      mesh.material.needsUpdate = true;
    }
    this.invalidate();
  }

  select(name) {
    if (this.selected && this.obstacles.has(this.selected)) {
      this.obstacles.get(this.selected).mesh.material.color.setHex(OBSTACLE);
    }
    this.selected = name && this.entry(name) ? name : null;
    if (this.selected) {
      const { mesh, data } = this.entry(this.selected);
      if (data.kind !== 'target') mesh.material.color.setHex(SELECTED);
      if (data.kind === 'target') this.transform.setMode('translate'); // a point: it only moves
      if (data.editable !== false) this.transform.attach(mesh);
      else this.transform.detach();
    } else {
      this.transform.detach();
    }
    this.invalidate();
  }

  /** The eyes' pose (12 numbers: position, rotation row by row; the gaze is its x axis):
   *  a line to each look target and the acceptable cone (half-angle in rad) along the gaze,
   *  as long as the farthest target. Hidden without eyes or look targets. */
  setSight(pose, targets, halfAngle) {
    for (const child of [...this.sight.children]) {
      this.sight.remove(child);
      disposeTree(child);
    }
    const looks = (targets || []).filter((t) => t.kind === 'look');
    this.sight.visible = !!pose && looks.length > 0;
    if (!this.sight.visible) return;
    const eyes = new THREE.Vector3(pose[0], pose[1], pose[2]);
    const gaze = new THREE.Vector3(pose[3], pose[6], pose[9]).normalize();
    let reach = 0.3;
    for (const t of looks) {
      const p = new THREE.Vector3(...t.point);
      reach = Math.max(reach, p.distanceTo(eyes));
      this.sight.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints([eyes, p]),
        new THREE.LineDashedMaterial({ color: 0x8e24aa, dashSize: 0.02, gapSize: 0.01 })).computeLineDistances());
    }
    const radius = Math.tan(halfAngle || 0.5236) * reach;
    const cone = new THREE.Mesh(new THREE.ConeGeometry(radius, reach, 32, 1, true),
      new THREE.MeshBasicMaterial({ color: 0x8e24aa, transparent: true, opacity: 0.12, depthWrite: false, side: THREE.DoubleSide }));
    // ConeGeometry points along +y with its apex at +reach/2: turn +y to -gaze, apex on the eyes
    cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0), gaze);
    cone.position.copy(eyes).addScaledVector(gaze, reach / 2);
    this.sight.add(cone);
    this.invalidate();
  }

  // --- markers ---
  setStall(stall) {
    this.stallMarker.visible = !!stall;
    if (stall) {
      this.stallMarker.position.set(...stall.hand);
      this.stallLabel.element.textContent = `stall: ${stall.kind || ''}`;
    }
    this.invalidate();
  }

  /** The live stream's markers as small spheres (null entries: missing); [] hides them. */
  setMarkers(points) {
    if (!this.markerGroup) {
      this.markerGroup = new THREE.Group();
      this.overlay.add(this.markerGroup);
    }
    const group = this.markerGroup;
    while (group.children.length < points.length) {
      group.add(new THREE.Mesh(new THREE.SphereGeometry(0.008, 10, 8), new THREE.MeshBasicMaterial({ color: 0xd81b60 })));
    }
    group.children.forEach((m, i) => {
      const p = points[i];
      m.visible = !!p;
      if (p) m.position.set(...p);
    });
    this.invalidate();
  }

  setViaPoints(points) {
    for (const child of [...this.viaGroup.children]) { this.viaGroup.remove(child); disposeTree(child); }
    points.forEach((p, i) => {
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.01, 14, 10), new THREE.MeshBasicMaterial({ color: 0x00acc1 }));
      m.position.set(...p);
      const tag = label(`via ${i + 1}`, 'label via');
      tag.position.set(0, 0, 0.025);
      m.add(tag);
      this.viaGroup.add(m);
    });
    this.invalidate();
  }

  /** Shows the drag handle at p (hides it for null); `redraw` false: with the next frame. */
  showHandle(p, redraw = true) {
    this.handle.visible = !!p;
    if (p) this.handle.position.set(...p);
    if (redraw) this.invalidate();
  }

  // --- camera ---
  bounds() {
    const box = new THREE.Box3();
    box.expandByObject(this.content);
    if (this.body) box.expandByObject(this.body.group);
    if (box.isEmpty()) box.set(new THREE.Vector3(-0.5, -0.5, 0), new THREE.Vector3(0.5, 0.5, 1.8));
    return box;
  }

  /** Frames everything along `direction` (from the centre toward the camera), or the current one. */
  fit(direction) {
    const box = this.bounds();
    const centre = box.getCenter(new THREE.Vector3());
    const radius = box.getBoundingSphere(new THREE.Sphere()).radius;
    const dir = (direction ? new THREE.Vector3(...direction) : this.camera.position.clone().sub(this.controls.target)).normalize();
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const distance = (radius / Math.sin(Math.min(fov, fov * this.camera.aspect) / 2)) * 1.05;
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).addScaledVector(dir, distance);
    this.camera.lookAt(centre);
    this.controls.update();
    this.invalidate();
  }

  // the manikin faces +x: the front view looks at the person's front from +x; the side view
  // at the right side from -y; the top view from above with +x up on the screen
  viewFront() { this.fit([1, 0, 0]); }
  viewSide() { this.fit([0, -1, 0]); }
  viewTop() { this.fit([-1e-3, 0, 1]); }

  /** Page pixel coordinates of a world point. */
  project(p) {
    const v = new THREE.Vector3(...p).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  ray(event) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(ndc, this.camera);
    return raycaster;
  }

  /** The obstacle under the pointer: {name, point} or null. */
  pickObstacle(event) {
    const meshes = [...this.obstacles.values()].map((o) => o.mesh);
    const hit = this.ray(event).intersectObjects(meshes, false)[0];
    return hit ? { name: hit.object.name, point: hit.point.toArray() } : null;
  }

  /** The target under the pointer (its tolerance sphere, at least 12 pixels wide): its key or null. */
  pickTarget(event) {
    for (const [key, t] of this.targets || []) {
      const c = this.project(t.mesh.position.toArray());
      if (Math.hypot(event.clientX - c.x, event.clientY - c.y) <= 12) return key;
      if (this.ray(event).intersectObject(t.pick, false).length) return key;
    }
    return null;
  }

  /** An obstacle's or a target's entry ({mesh, data}) by its selection key. */
  entry(name) {
    return this.obstacles.get(name) || this.targets?.get(name) || null;
  }

  /** Whether the pointer is on the drag handle (or within 20 pixels of its centre). */
  pickHandle(event) {
    if (!this.handle.visible) return false;
    const c = this.project(this.handle.position.toArray());
    if (Math.hypot(event.clientX - c.x, event.clientY - c.y) <= 20) return true;
    return this.ray(event).intersectObject(this.handle, false).length > 0;
  }

  /** The point under the pointer on the plane through `through` facing the camera. */
  pickPlane(event, through) {
    const normal = this.camera.getWorldDirection(new THREE.Vector3());
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, new THREE.Vector3(...through));
    const point = this.ray(event).ray.intersectPlane(plane, new THREE.Vector3());
    return point ? point.toArray() : null;
  }
}
