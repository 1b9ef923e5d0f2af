// The robot or manikin as three.js objects: one group per link, built once from
// scene.robot.links (shapes in the link's frame), placed by a snapshot's `poses`
// (12 numbers per link: position, then the 3x3 rotation row-major), coloured per body part,
// red where colliding, or by RULA grand score.
import * as THREE from 'three';

const PART_COLOURS = {
  head: 0xe2b48c, neck: 0xe2b48c, hand: 0xd9a37a, right_hand: 0xd9a37a, left_hand: 0xd9a37a,
  trunk: 0x4a7fb5, torso: 0x4a7fb5, pelvis: 0x3c6690,
  right_arm: 0x3f9f6f, left_arm: 0x7fb86a,
  right_leg: 0x6f5fa8, left_leg: 0x9486c4, right_foot: 0x55557a, left_foot: 0x55557a,
};
const FALLBACK = [0x8d8d8d, 0x5a9bd4, 0xc28f5c, 0x78a75a, 0xa0729b, 0x5aa6a0];
const COLLIDING = 0xe53935;
// RULA grand score 1..7: 1-2 acceptable (green), 3-4 investigate (yellow), 5-6 soon (orange),
// 7 now (red).
export function rulaColour(score) {
  if (score <= 2) return 0x43a047;
  if (score <= 4) return 0xfdd835;
  if (score <= 6) return 0xfb8c00;
  return 0xd32f2f;
}

export function partColour(part, index) {
  if (part in PART_COLOURS) return PART_COLOURS[part];
  for (const key of Object.keys(PART_COLOURS)) if (part && part.includes(key)) return PART_COLOURS[key];
  return FALLBACK[index % FALLBACK.length];
}

const Y = new THREE.Vector3(0, 1, 0);

function linkMesh(link, material) {
  const a = new THREE.Vector3(...(link.a || [0, 0, 0]));
  if (link.kind === 'box') {
    const mesh = new THREE.Mesh(new THREE.BoxGeometry(...link.size), material);
    mesh.position.copy(a); // a box link is centred at a, its axes along the frame's
    return mesh;
  }
  if (link.kind === 'sphere') {
    const mesh = new THREE.Mesh(new THREE.SphereGeometry(link.radius, 16, 12), material);
    mesh.position.copy(a);
    return mesh;
  }
  const b = new THREE.Vector3(...(link.b || link.a || [0, 0, 0]));
  const axis = b.clone().sub(a);
  const length = axis.length();
  const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(link.radius, length, 6, 14), material);
  mesh.position.copy(a).add(b).multiplyScalar(0.5);
  if (length > 1e-9) mesh.quaternion.setFromUnitVectors(Y, axis.normalize());
  return mesh;
}

/** Sets a Matrix4 from 12 numbers: position, then the rotation row-major. */
export function poseMatrix(p, m = new THREE.Matrix4()) {
  return m.set(p[3], p[4], p[5], p[0], p[6], p[7], p[8], p[1], p[9], p[10], p[11], p[2], 0, 0, 0, 1);
}

export class Body {
  constructor(robot) {
    this.robot = robot;
    this.group = new THREE.Group();
    this.group.name = 'robot';
    this.links = robot.links.map((link, i) => {
      const base = partColour(link.part, i);
      const material = new THREE.MeshLambertMaterial({ color: base });
      const frame = new THREE.Group();
      frame.name = link.name;
      frame.matrixAutoUpdate = false;
      frame.add(linkMesh(link, material));
      this.group.add(frame);
      return { frame, material, base };
    });
    this.colliding = new Set();
    this.scores = null; // RULA grand score for every link, or null
  }

  /** Places every link's frame; poses: one 12-number array per link. */
  setPoses(poses) {
    if (!poses) return;
    const n = Math.min(poses.length, this.links.length);
    for (let i = 0; i < n; i++) {
      poseMatrix(poses[i], this.links[i].frame.matrix);
      this.links[i].frame.matrixWorldNeedsUpdate = true;
    }
  }

  setColliding(indices) {
    this.colliding = new Set(indices || []);
    this.recolour();
  }

  /** score: a RULA grand score for the whole body, or null for the part colours. */
  setRula(score) {
    this.rula = score;
    this.recolour();
  }

  recolour() {
    this.links.forEach((link, i) => {
      let colour = link.base;
      if (this.rula != null) colour = rulaColour(this.rula);
      if (this.colliding.has(i)) colour = COLLIDING;
      link.material.color.setHex(colour);
      link.material.emissive.setHex(this.colliding.has(i) ? 0x400000 : 0x000000);
    });
  }

  dispose() {
    this.group.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
  }
}
