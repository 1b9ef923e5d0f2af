// The studio page: loads the scene, follows the planner's event stream, wires the panels and
// exposes `window.studio` for tests and measurements.
import * as api from './api.js';
import { View } from './view.js';
import { Units } from './units.js';
import { PlannerPanel } from './planner.js';
import { InterventionsPanel } from './interventions.js';
import { DesignPanel } from './design.js';
import { EvaluationPanel } from './evaluation.js';

const $ = (id) => document.getElementById(id);
const WAITING = new Set(['stalled', 'paused']);

class App {
  constructor() {
    this.view = new View($('view'));
    this.units = new Units();
    this.scene = null;
    this.snapshot = null; // the latest snapshot
    this.lastStall = null;
    this.lastResult = null;
    this.lastEvaluation = null;
    this.snapshotsPerSecond = 0;
    this.posture = null; // the posture drawn now
    this.hand = [0, 0, 1]; // the hand drawn now
    this.preview = false; // a posture from the sliders or the drag is drawn, not the planner's
    this.timelineShown = false; // a result's frame is drawn
    this.log = []; // recent events in order (window.studio.log)
    this.logCount = 0; // events ever recorded
    this.planner = new PlannerPanel(this);
    this.interventions = new InterventionsPanel(this);
    this.design = new DesignPanel(this);
    this.evaluation = new EvaluationPanel(this);
    $('view-front').onclick = () => this.view.viewFront();
    $('view-side').onclick = () => this.view.viewSide();
    $('view-top').onclick = () => this.view.viewTop();
    $('view-fit').onclick = () => this.view.fit();
    $('save').onclick = () => this.save();
  }

  /** The client function every button uses; errors go to the message area. */
  async command(obj) {
    const reply = await api.command(obj);
    if (!reply.ok) this.message('error', `${obj.cmd}: ${reply.error || 'failed'}`);
    else if (obj.cmd === 'guide_points') this.interventions.onGuidePoints(obj.points);
    return reply;
  }

  /** A person's intervention for the pending stall; the reply or the next snapshot counts it. */
  async queue(obj) {
    // While merely paused the sliders and the drag preview postures (with their collisions);
    // the planner takes answers at a stall only (docs/studio.md).
    if (this.snapshot?.state !== 'stalled') {
      this.message('info', `${obj.cmd}: previewed only; the planner takes answers at a stall (Step or Run until it stalls)`);
      return { ok: false, error: 'not at a stall' };
    }
    const reply = await this.command(obj);
    if (reply.ok && Number.isFinite(reply.queued)) $('queued').textContent = reply.queued;
    if (reply.ok) this.message('info', `queued ${obj.cmd}`);
    return reply;
  }

  message(level, text) {
    const li = document.createElement('li');
    li.className = level;
    li.textContent = `${new Date().toLocaleTimeString()} ${text}`;
    const list = $('messages');
    list.prepend(li);
    while (list.children.length > 100) list.lastChild.remove();
  }

  async start() {
    api.subscribe({
      snapshot: (s) => this.onSnapshot(s),
      stall: (s) => this.onStall(s),
      result: (r) => this.onResult(r),
      scene: () => this.reloadScene(),
      population: (p) => this.design.showPopulation(p),
      live: (l) => this.onLive(l),
      message: (m) => this.message(m.level || 'info', m.text),
      error: (text) => { if (this.ready) this.message('warning', text); },
    });
    try {
      await this.reloadScene();
      let state = null;
      try { state = await api.getState(); } catch { /* a server without /api/state: pose the start */ }
      if (state?.poses && !this.snapshot) this.onSnapshot(state);
      if (!this.snapshot && this.scene.start) {
        const reply = await api.command({ cmd: 'pose', posture: this.scene.start });
        if (reply.ok) this.draw({ ...reply, posture: this.scene.start });
      }
      this.view.fit([-0.45, -1, 0.5]); // from the person's right, a little behind: the arm and the opening
      await this.view.nextFrame();
      $('loading').hidden = true;
      this.timeToReady = performance.now();
      this.ready = true;
    } catch (err) {
      $('loading').textContent = `could not load the scene: ${err.message}`;
      this.message('error', err.message);
    }
  }

  async reloadScene() {
    const scene = await api.getScene();
    this.scene = scene;
    this.units = new Units(scene.units);
    $('scene-name').textContent = scene.name || 'manikin studio';
    $('scene-description').textContent = scene.description || '';
    document.title = `${scene.name} – manikin studio`;
    $('grid-label').textContent = `grid ${Number(this.units.toLength(0.1).toFixed(2))} ${this.units.length}`;
    this.view.setScene(scene);
    this.interventions.onScene(scene);
    this.design.onScene(scene);
    if (this.snapshot) { // shown again in the scene's units, on the new robot
      this.draw(this.snapshot);
      this.planner.onSnapshot(this.snapshot, false);
      this.interventions.onSnapshot(this.snapshot);
    }
  }

  /** Draws a posture's link poses, colouring and hand (a snapshot, a `pose` or `ik` reply). */
  draw(d) {
    if (!this.view.body) return;
    this.view.body.setPoses(d.poses);
    const eyes = this.scene?.robot?.eyes;
    if (eyes != null) this.view.setSight(d.poses?.[eyes], this.scene.targets, this.scene.cones?.acceptable);
    this.view.body.setColliding(d.colliding);
    if (d.hand) this.hand = d.hand.slice();
    if (d.posture) this.posture = d.posture.slice();
    this.view.invalidate();
  }

  endPreview() {
    this.preview = false;
    if (this.snapshot) {
      this.draw(this.snapshot);
      this.interventions.showPosture(this.snapshot.posture);
    }
  }

  clearRun() {
    this.view.setTrace(this.view.trace, []);
    this.view.setStall(null);
    this.planner.clearStall();
    this.planner.clearResult();
    this.timelineShown = false;
    this.lastIteration = -1;
    this.interventions.clearVia();
  }

  /** The order of events, for tests: {type, seq, state, iteration, status}. */
  record(type, d) {
    this.log.push({ type, seq: d.seq, state: d.state, iteration: d.iteration, status: d.status, distance: d.distance ?? d.final_distance });
    if (this.log.length > 2000) this.log.splice(0, 1000);
    this.logCount += 1;
  }

  onSnapshot(s) {
    this.record('snapshot', s);
    const previous = this.snapshot;
    this.snapshot = s;
    if (s.state === 'idle' || (previous && s.iteration < previous.iteration)) this.clearRun();
    if (s.state === 'running') {
      this.preview = false;
      this.timelineShown = false;
      this.planner.clearStall();
    }
    if (!WAITING.has(s.state)) this.preview = false;
    if (s.hand && s.iteration !== this.lastIteration) {
      this.view.addTracePoint(this.view.trace, s.hand);
      this.lastIteration = s.iteration;
    }
    if (!this.preview && !this.timelineShown) this.draw(s);
    this.planner.onSnapshot(s);
    this.interventions.onSnapshot(s);
  }

  /** A live motion-capture frame retargeted by the server: the manikin follows it (unless a
   *  preview or the timeline is shown), its markers are drawn, the latency is shown. */
  onLive(l) {
    this.live = l;
    this.liveCount = (this.liveCount || 0) + 1;
    this.liveLatencies = this.liveLatencies || [];
    this.liveLatencies.push(l.latency_ms);
    if (this.liveLatencies.length > 1000) this.liveLatencies.shift();
    if (!this.preview && !this.timelineShown) {
      this.draw({ poses: l.poses, posture: l.posture, hand: l.hand, colliding: [] });
      this.view.setMarkers(l.markers || []);
    }
    $('live-section').hidden = false;
    const rms = l.rms_mm == null ? '–' : `${l.rms_mm.toFixed(1)} mm`;
    $('live-status').textContent = `frame ${l.frame} · ${l.taken} taken, ${l.dropped} dropped · marker RMS ${rms} · ` +
      `latency ${l.latency_ms.toFixed(1)} ms`;
  }

  onStall(stall) {
    this.record('stall', stall);
    this.lastStall = stall;
    if (stall.trace?.length) this.view.setTrace(this.view.trace, stall.trace); // the whole way here
    this.view.setStall(stall);
    this.planner.onStall(stall);
  }

  onResult(result) {
    this.record('result', result);
    this.lastResult = result;
    this.planner.onResult(result);
    if (result.frames?.hand?.length) this.view.setTrace(this.view.trace, result.frames.hand);
    this.evaluation.colour();
  }

  /** Draws one timeline frame. */
  showFrame(poses, time) {
    this.timelineShown = true;
    this.view.body?.setPoses(poses);
    this.view.body?.setColliding([]);
    this.evaluation.colour(time);
    this.view.invalidate();
  }

  timelineTime() { return this.planner.currentTime(); }

  clickScene(event) { this.design.click(event); }

  async save() {
    const file = $('save-file').value.trim();
    const reply = await this.command(file ? { cmd: 'save', file } : { cmd: 'save' });
    if (reply.ok) {
      $('saved-path').textContent = `saved to ${reply.file}`;
      this.message('info', `saved ${reply.file}`);
    }
    return reply;
  }
}

const app = new App();
window.studio = {
  get ready() { return !!app.ready; },
  get timeToReady() { return app.timeToReady; },
  get lastSnapshot() { return app.snapshot; },
  get snapshotsPerSecond() { return app.snapshotsPerSecond; },
  get lastStall() { return app.lastStall; },
  get lastResult() { return app.lastResult; },
  get lastEvaluation() { return app.lastEvaluation; },
  get queued() { return app.snapshot?.queued ?? 0; },
  get dragTimes() { return app.interventions.dragTimes; },
  get ikTimes() { return app.interventions.ikTimes; },
  get runSnapshots() { return app.planner.runSnapshots; },
  get log() { return app.log; },
  get live() { return app.live; },
  get liveCount() { return app.liveCount || 0; },
  get liveLatencies() { return (app.liveLatencies || []).slice(); },
  get logCount() { return app.logCount; },
  project: (p) => app.view.project(p),
  handPosition: () => app.hand.slice(),
  command: (obj) => app.command(obj),
  app,
};
app.start();
