// The person's interventions, for a stalled or paused planner: a new step, a new posture
// from joint sliders (previewed with `pose`), via-points clicked in the scene, the hand
// dragged (each move an `ik`, the collision-free postures queued as a guide), and Resume /
// Ask escape / Undo.
import { LatestOnly } from './api.js';
import { deg } from './units.js';

const $ = (id) => document.getElementById(id);
const MAX_GUIDE = 30;

/** At most `max` postures, evenly spaced, the last one always kept. */
export function decimate(list, max = MAX_GUIDE) {
  if (list.length <= max) return list.slice();
  const out = [];
  for (let k = 0; k < max; k++) out.push(list[Math.round((k * (list.length - 1)) / (max - 1))]);
  return out;
}

export class InterventionsPanel {
  constructor(app) {
    this.app = app;
    this.viaPoints = []; // clicked, not yet queued
    this.queuedVia = []; // queued or applied in this run (markers only)
    this.mode = null; // 'via' | 'drag' | null
    this.dragTimes = []; // ms from a pointermove to the frame that shows its posture
    this.ikTimes = []; // ms of each ik request's round trip
    this.poser = new LatestOnly((reply) => this.onPose(reply));
    this.ik = new LatestOnly((reply, tag, ms) => { this.ikTimes.push(ms); this.onIk(reply, tag); });
    $('step-slider').onchange = () => app.queue({ cmd: 'set_step', step: this.sliderStep() });
    $('step-slider').oninput = () => this.showSliderStep();
    $('via-mode').onclick = () => this.setMode(this.mode === 'via' ? null : 'via');
    $('drag-mode').onclick = () => this.setMode(this.mode === 'drag' ? null : 'drag');
    $('via-clear').onclick = () => { this.viaPoints = []; this.showVia(); };
    $('resume').onclick = () => this.resume();
    $('escape').onclick = () => app.command({ cmd: 'escape' });
    $('undo').onclick = async () => {
      const reply = await app.command({ cmd: 'undo' });
      if (reply.ok) app.endPreview();
    };
    const view = app.view.container;
    view.addEventListener('pointerdown', (e) => this.pointerDown(e), true); // before the orbit
    view.addEventListener('pointermove', (e) => this.pointerMove(e), true);
    view.addEventListener('pointerup', (e) => this.pointerUp(e), true);
  }

  onScene(scene) {
    const units = this.app.units;
    const step = scene.step || 0.05;
    const stepKey = `${step} ${units.angle}`;
    if (stepKey !== this.stepKey) { // the scene event after an edit keeps the person's slider
      this.stepKey = stepKey;
      const slider = $('step-slider');
      slider.min = units.toAngle(step / 10);
      slider.max = units.toAngle(step * 4);
      slider.step = 'any';
      slider.value = units.toAngle(step);
      this.showSliderStep();
    }
    const joints = scene.robot?.joints || [];
    const jointsKey = `${JSON.stringify(joints)} ${units.length}`;
    if (jointsKey !== this.jointsKey) {
      this.jointsKey = jointsKey;
      this.buildJoints(joints);
    }
  }

  sliderStep() { return this.app.units.fromAngle(Number($('step-slider').value)); }
  showSliderStep() { $('step-slider-value').textContent = this.app.units.angleText(this.sliderStep()); }

  /** A joint's display: degrees for a revolute joint, the file's length unit for a prismatic one. */
  jointScale(j) {
    const u = this.app.units;
    return j.revolute === false ? { k: u.toLength(1), unit: ` ${u.length}`, step: 0.1 } : { k: deg(1), unit: '°', step: 0.5 };
  }

  buildJoints(joints) {
    const box = $('joints');
    box.textContent = '';
    this.sliders = [];
    const groups = new Map();
    joints.forEach((j, i) => {
      const name = j.group || 'joints';
      if (!groups.has(name)) groups.set(name, []);
      groups.get(name).push([j, i]);
    });
    const open = groups.has('right_arm') ? 'right_arm' : [...groups.keys()][0];
    for (const [name, list] of groups) {
      const details = document.createElement('details');
      details.id = `group-${name}`;
      details.open = name === open;
      const summary = document.createElement('summary');
      summary.textContent = `${name.replace(/_/g, ' ')} (${list.length})`;
      details.appendChild(summary);
      for (const [j, i] of list) {
        const scale = this.jointScale(j);
        const row = document.createElement('label');
        row.className = 'joint';
        const title = document.createElement('span');
        title.textContent = title.title = j.name;
        const input = document.createElement('input');
        Object.assign(input, { type: 'range', id: `joint-${i}`, min: j.lower * scale.k, max: j.upper * scale.k, step: scale.step });
        const value = document.createElement('span');
        value.className = 'num';
        row.append(title, input, value);
        input.oninput = () => this.jointInput(i);
        input.onchange = () => this.app.queue({ cmd: 'set_posture', posture: this.editPosture.slice() });
        this.sliders[i] = { input, row, value, scale };
        details.appendChild(row);
      }
      box.appendChild(details);
    }
  }

  /** The panel follows a new planner state and posture (unless the person is editing). */
  onSnapshot(s) {
    const waiting = s.state === 'stalled' || s.state === 'paused';
    $('interventions-controls').disabled = !waiting;
    $('answers').textContent = s.answers ? `${s.answers} answer${s.answers > 1 ? 's' : ''} of the person applied` : '';
    if (!waiting && this.mode) this.setMode(null);
    if (!this.app.preview && s.posture) this.showPosture(s.posture);
    if (this.mode === 'drag' && !this.dragging) this.app.view.showHandle(this.app.hand);
  }

  showPosture(q) {
    this.editPosture = q.slice();
    const planner = this.app.snapshot?.posture;
    this.sliders?.forEach((s, i) => {
      if (!s) return;
      s.input.value = q[i] * s.scale.k;
      s.value.textContent = `${(q[i] * s.scale.k).toFixed(1)}${s.scale.unit}`;
      s.row.classList.toggle('moved', Math.abs(q[i] - (planner?.[i] ?? q[i])) > 1e-6);
    });
  }

  jointInput(i) {
    if (!this.editPosture) return;
    this.editPosture[i] = Number(this.sliders[i].input.value) / this.sliders[i].scale.k;
    this.showPosture(this.editPosture);
    this.app.preview = true;
    this.poser.send({ cmd: 'pose', posture: this.editPosture.slice() });
  }

  onPose(reply) {
    if (!reply.ok) { this.app.message('error', `pose: ${reply.error}`); return; }
    this.app.draw(reply);
  }

  setMode(mode) {
    if (this.mode === 'via' && mode !== 'via') this.queueVia();
    this.mode = mode;
    $('via-mode').setAttribute('aria-pressed', mode === 'via');
    $('drag-mode').setAttribute('aria-pressed', mode === 'drag');
    this.app.view.container.classList.toggle('via', mode === 'via');
    this.app.view.container.classList.toggle('drag', mode === 'drag');
    this.app.view.showHandle(mode === 'drag' ? this.app.hand : null);
    $('mode-hint').textContent = mode === 'via' ? 'click: a via-point on the plane through the hand; shift-click: on an obstacle'
      : mode === 'drag' ? 'drag the yellow handle to move the hand' : 'orbit: drag, pan: right drag, zoom: wheel';
  }

  /** guide_points went to the server (from this panel or window.studio.command): markers. */
  onGuidePoints(points) {
    this.queuedVia.push(...points);
    this.showVia();
  }

  clearVia() {
    this.viaPoints = [];
    this.queuedVia = [];
    this.showVia();
  }

  showVia() {
    this.app.view.setViaPoints([...this.queuedVia, ...this.viaPoints]);
    const n = this.viaPoints.length;
    $('via-count').textContent = n ? `${n} via-point${n > 1 ? 's' : ''} (queued as one guide when the mode ends or on Resume)` : '';
  }

  /** Queues the clicked via-points as one guide_points intervention. */
  async queueVia() {
    if (!this.viaPoints.length) return;
    const points = this.viaPoints.map((p) => p.slice());
    this.viaPoints = [];
    await this.app.queue({ cmd: 'guide_points', points });
    this.showVia();
  }

  async resume() {
    if (this.mode) this.setMode(null);
    await this.queueVia();
    await this.poser.idle();
    this.app.endPreview();
    await this.app.command({ cmd: 'resume' });
  }

  // --- pointer: via-point clicks and the hand drag ---
  pointerDown(e) {
    if (e.button !== 0) return;
    this.down = { x: e.clientX, y: e.clientY };
    if (this.mode === 'drag' && this.app.view.pickHandle(e)) {
      e.stopPropagation();
      this.app.view.controls.enabled = false;
      this.app.view.container.setPointerCapture?.(e.pointerId);
      this.dragging = { plane: this.app.hand.slice(), trace: [], pending: [], seq: 0 };
      this.ikPosture = (this.app.posture || this.app.snapshot?.posture || []).slice();
    }
  }

  pointerMove(e) {
    const d = this.dragging;
    if (!d) return;
    e.stopPropagation();
    const point = this.app.view.pickPlane(e, d.plane);
    if (!point) return;
    this.app.view.showHandle(point, false); // drawn with the ik answer's frame: one frame a move
    d.seq += 1;
    d.pending.push({ seq: d.seq, t: performance.now() });
    this.app.preview = true;
    this.ik.send({ cmd: 'ik', point, seed: this.ikPosture.slice() }, d.seq);
  }

  onIk(reply, seq) {
    const d = this.dragging || this.lastDrag;
    if (!reply.ok) { this.app.message('error', `ik: ${reply.error}`); return; }
    this.ikPosture = reply.posture.slice();
    this.app.draw(reply);
    this.showPosture(reply.posture);
    if (d && (!reply.colliding || reply.colliding.length === 0)) d.trace.push(reply.posture.slice());
    if (!d) return;
    const answered = d.pending.filter((m) => m.seq <= seq);
    d.pending = d.pending.filter((m) => m.seq > seq);
    this.app.view.nextFrame().then((t) => { for (const m of answered) this.dragTimes.push(t - m.t); });
  }

  async pointerUp(e) {
    if (this.dragging) {
      e.stopPropagation();
      const d = this.dragging;
      this.lastDrag = d;
      this.dragging = null;
      this.app.view.controls.enabled = true;
      await this.ik.idle();
      this.app.view.showHandle(this.app.hand);
      const postures = decimate(d.trace);
      if (postures.length) await this.app.queue({ cmd: 'guide_postures', postures });
      else this.app.message('warning', 'the drag found no collision-free posture: nothing queued');
      return;
    }
    const down = this.down;
    this.down = null;
    if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) return; // an orbit, not a click
    if (this.mode === 'via') {
      let point;
      if (e.shiftKey) {
        point = this.app.view.pickObstacle(e)?.point;
        if (!point) this.app.message('warning', 'shift-click: no obstacle under the pointer');
      } else {
        point = this.app.view.pickPlane(e, this.app.hand);
      }
      if (point) { this.viaPoints.push(point); this.showVia(); }
    } else if (!this.mode) {
      this.app.clickScene(e);
    }
  }
}
