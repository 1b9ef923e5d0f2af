// The evaluation panel: `evaluate` for the current member; status, RULA (max grand score and
// its plot), remaining force (min and plot), joint torques (the 4 joints of highest peak),
// visibility; and the manikin coloured by RULA at the timeline's current time.
import { linePlot } from './plot.js';

const $ = (id) => document.getElementById(id);
const pct = (v) => (Number.isFinite(v) ? `${v.toFixed(1)} %` : '–');
const mean = (a) => a.reduce((s, v) => s + v, 0) / (a.length || 1);

/** Index of the sample of `times` nearest to t (times ascending). */
export function nearestIndex(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (times[mid] < t) lo = mid + 1;
    else hi = mid;
  }
  if (lo > 0 && Math.abs(times[lo - 1] - t) <= Math.abs(times[lo] - t)) return lo - 1;
  return lo;
}

/** The joints with the highest peak |torque|: [{name, y}] for the top n. */
export function topTorques(member, n = 4) {
  const torque = member.torque || [];
  const names = member.joints || [];
  const count = torque[0]?.length || 0;
  const joints = [];
  for (let j = 0; j < count; j++) {
    const y = torque.map((row) => row[j]);
    joints.push({ name: names[j] || `joint ${j}`, y, peak: Math.max(...y.map(Math.abs)) });
  }
  return joints.sort((a, b) => b.peak - a.peak).slice(0, n);
}

function visibilityText(v) {
  if (!v) return '–';
  const value = (x) => (Array.isArray(x) ? (x.length ? mean(x) : NaN) : x);
  const acceptable = value(v.acceptable_percent);
  const optimal = value(v.optimal_percent);
  if (!Number.isFinite(acceptable) && !Number.isFinite(optimal)) return '–';
  const note = Array.isArray(v.acceptable_percent) ? ' (mean)' : '';
  return `${pct(acceptable)} / ${pct(optimal)}${note}`;
}

export class EvaluationPanel {
  constructor(app) {
    this.app = app;
    this.plots = [];
    $('evaluate').onclick = () => this.evaluate();
    $('rula-colour').onchange = () => this.colour();
  }

  async evaluate() {
    const button = $('evaluate');
    button.disabled = true;
    button.textContent = 'Evaluating…';
    const reply = await this.app.command({ cmd: 'evaluate' });
    button.disabled = false;
    button.textContent = 'Evaluate';
    // The server's RULA at each frame of the last result's timeline (the evaluation's own
    // samples are of its timed, shortcut motion, on another time axis).
    this.framesRula = reply.ok && Array.isArray(reply.frames_rula) ? reply.frames_rula : null;
    if (reply.ok) this.show(reply.evaluation);
    return reply;
  }

  /** The member's entry of an evaluation: the current member's, else the first. */
  memberOf(evaluation) {
    const members = evaluation?.members || [];
    return members.find((m) => m.member === this.app.scene?.member) || members[0] || null;
  }

  show(evaluation) {
    this.app.lastEvaluation = evaluation;
    const m = this.memberOf(evaluation);
    this.member = m;
    $('eval-summary').hidden = !m;
    if (!m) { this.app.message('warning', 'the evaluation has no member'); return; }
    const time = m.time || [];
    $('eval-status').textContent = m.status ?? '–';
    $('rula-max').textContent = m.rula?.max_grand ?? '–';
    $('min-force').textContent = pct(m.fatigue?.min_remaining_force_percent);
    // accessibility of each reach: distinct solutions and the population share (evaluation.md)
    const access = (m.tasks || []).filter((t) => t.accessibility).map((t) => {
      const a = t.accessibility;
      return `${t.name}: ${a.distinct} distinct of ${a.reached}/${a.solutions} reaching strategies, ` +
        `population ${pct(100 * (a.population_share ?? NaN))}`;
    });
    $('accessibility').textContent = access.length ? access.join('; ') : '–';
    const taskVisibility = (m.tasks || []).map((t) => t.visibility).find(Boolean);
    $('visibility').textContent = visibilityText(m.visibility?.acceptable_percent != null ? m.visibility : taskVisibility);
    $('visibility').title = 'acceptable / optimal share of the component seen';
    this.plots = [];
    if (m.rula?.grand) {
      this.plots.push(linePlot($('plot-rula'), time, [{ name: 'RULA grand', y: m.rula.grand }],
        { title: 'RULA grand score', yMin: 1, yMax: 7, step: true }));
    }
    if (m.fatigue?.remaining_force_percent) {
      this.plots.push(linePlot($('plot-fatigue'), time, [{ name: 'remaining force', y: m.fatigue.remaining_force_percent }],
        { title: 'remaining force', unit: '%' }));
    }
    const torques = topTorques(m);
    if (torques.length) {
      this.plots.push(linePlot($('plot-torque'), time, torques, { title: 'joint torques (top 4 by peak)', unit: 'N m', height: 130 }));
    }
    this.colour();
  }

  /** RULA grand score at the timeline's time t (s): the server's score of that frame's posture
   *  when it sent one per frame, else the evaluation's sample nearest in time. */
  scoreAt(t) {
    const frames = this.app.lastResult?.frames;
    if (this.framesRula && t != null && frames?.time?.length === this.framesRula.length)
      return this.framesRula[nearestIndex(frames.time, t)];
    const m = this.member;
    if (!m?.rula?.grand?.length) return null;
    if (t == null || !m.time?.length) return m.rula.max_grand ?? Math.max(...m.rula.grand);
    return m.rula.grand[nearestIndex(m.time, t)];
  }

  /** Colours the manikin (and marks the plots) for the timeline's current time. */
  colour(t = this.app.timelineTime()) {
    for (const p of this.plots) p.setMarker(t);
    const body = this.app.view.body;
    if (!body) return;
    body.setRula($('rula-colour').checked ? this.scoreAt(t) : null);
    this.app.view.invalidate();
  }
}
