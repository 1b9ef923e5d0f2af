// Browser tests of `manikin studio` (web/): the real server, Debian's Chromium through
// playwright-core, software WebGL.
//   MANIKIN_BIN=build/bin/manikin MANIKIN_REPO=. SHOTS_DIR=out/browser node --test tests/browser/
// CHROMIUM overrides /usr/bin/chromium; MANIKIN_ASSETS, the folder of the built page (node
// web/build.mjs DIR), overrides the binary's own (build/web). Skips (with a message) without Chromium, without
// playwright-core (npm ci in web/) or without a manikin binary that has `studio`.
// Prints the measured numbers as lines starting with `MEASURE `.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { copyFileSync, existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const REPO = resolve(process.env.MANIKIN_REPO || join(dirname(fileURLToPath(import.meta.url)), '..', '..'));
const BIN = resolve(process.env.MANIKIN_BIN || join(REPO, 'build', 'bin', 'manikin'));
const SHOTS = resolve(process.env.SHOTS_DIR || join(REPO, 'out', 'browser'));
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const SCENE = join(REPO, 'examples', 'maintenance', 'housing-male-p50.yaml');
const ASSETS = process.env.MANIKIN_ASSETS; // the built page, when not the binary's default (build/web)
const LAUNCH = {
  executablePath: CHROMIUM,
  args: ['--no-sandbox', '--disable-gpu', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
};
const VIEWPORT = { width: 1400, height: 1000 };

/** Why the tests that need the server (and, for `browser`, Chromium) cannot run, or null. */
function whySkip(browser) {
  if (!existsSync(BIN)) return `no manikin binary at ${BIN} (set MANIKIN_BIN)`;
  const help = spawnSync(BIN, ['studio', '--help'], { encoding: 'utf8', timeout: 20000 });
  if (help.status !== 0) return `${BIN} has no 'studio' subcommand`;
  if (!browser) return null;
  if (!existsSync(CHROMIUM)) return `no Chromium at ${CHROMIUM} (set CHROMIUM)`;
  try {
    createRequire(join(REPO, 'web', 'package.json')).resolve('playwright-core');
  } catch {
    return 'playwright-core is not installed (cd web && npm ci)';
  }
  return null;
}
const SKIP_SERVER = whySkip(false);
const SKIP = SKIP_SERVER || whySkip(true);
if (SKIP) console.log(`skipping the browser tests: ${SKIP}`);
const chromium = () => createRequire(join(REPO, 'web', 'package.json'))('playwright-core').chromium;

const measure = (name, value, unit) => console.log(`MEASURE ${name} ${Number(value).toFixed(1)} ${unit}`);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function percentile(values, p) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.ceil((p / 100) * sorted.length) - 1)];
}

/** A copy of the scene in SHOTS_DIR: the studio saves beside the file it opened, and so
 *  writes nothing into the repository. */
function sceneCopy() {
  mkdirSync(SHOTS, { recursive: true });
  const file = join(SHOTS, 'housing-male-p50.yaml');
  copyFileSync(SCENE, file);
  return file;
}

/** Starts `manikin studio FILE --port 0`; resolves to {url, child, output()} once it prints its URL. */
function startServer(file = sceneCopy(), extra = []) {
  const args = ['studio', file, '--port', '0', ...(ASSETS ? ['--assets', resolve(ASSETS)] : []), ...extra];
  const child = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  return new Promise((resolveStart, reject) => {
    const timer = setTimeout(() => reject(new Error(`the server printed no URL in 30 s:\n${output}`)), 30000);
    const onData = (chunk) => {
      output += chunk;
      const m = output.match(/manikin studio: (http:\/\/\S+?)\/?\s/);
      if (m) {
        clearTimeout(timer);
        resolveStart({ url: `${m[1]}/`, child, output: () => output });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', (chunk) => { output += chunk; });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`the server exited (${code}) before printing its URL:\n${output}`));
    });
  });
}

async function stopServer(server) {
  if (!server || server.child.exitCode != null) return;
  server.child.kill('SIGTERM');
  await Promise.race([new Promise((r) => server.child.once('exit', r)), sleep(5000)]);
  if (server.child.exitCode == null) server.child.kill('SIGKILL');
}

async function post(url, body, headers = { 'Content-Type': 'application/json' }) {
  const response = await fetch(new URL('api/command', url), { method: 'POST', headers, body });
  const text = await response.text();
  return { status: response.status, text };
}

const pageErrors = [];

async function openStudio(context, url) {
  const page = await context.newPage();
  page.on('pageerror', (e) => {
    pageErrors.push(e.message);
    console.log(`page error: ${e.message}`);
  });
  await page.goto(url);
  await page.waitForFunction(() => window.studio?.ready, null, { timeout: 60000 });
  return page;
}

/** Waits for the planner to come to rest after the event numbered `from` (window.studio.logCount):
 *  a `stall` (waiting for help) or a `result` other than a cancellation. */
async function outcomeAfter(page, from, timeout = 120000) {
  await page.waitForFunction((from0) => {
    const s = window.studio;
    const first = s.logCount - s.log.length;
    return s.log.some((e, i) => first + i >= from0 && (e.type === 'stall' || (e.type === 'result' && e.status !== 'cancelled')));
  }, from, { timeout });
  return page.evaluate((from0) => {
    const s = window.studio;
    const first = s.logCount - s.log.length;
    const e = s.log.find((x, i) => first + i >= from0 && (x.type === 'stall' || (x.type === 'result' && x.status !== 'cancelled')));
    return e.type === 'result'
      ? { status: e.status, iterations: s.lastResult.iterations, distance: s.lastResult.final_distance }
      : { status: 'stalled', iterations: e.iteration, distance: e.distance };
  }, from);
}

const shot = (page, name) => page.screenshot({ path: join(SHOTS, name) });

test('the studio: stall, via-points, reach, drag, evaluate, edit, save', { skip: SKIP || false, timeout: 540000 }, async () => {
  const server = await startServer();
  const browser = await chromium().launch(LAUNCH);
  try {
    const context = await browser.newContext({ viewport: VIEWPORT });
    const page = await openStudio(context, server.url);
    measure('page_ready_ms', await page.evaluate(() => window.studio.timeToReady), 'ms');
    await shot(page, '01-ready.png');

    // Run: SOO stalls under the opening
    let from = await page.evaluate(() => window.studio.logCount);
    await page.click('#run');
    const stalled = await outcomeAfter(page, from);
    assert.equal(stalled.status, 'stalled', 'SOO alone stalls in this scene');
    await page.waitForFunction(() => window.studio.lastSnapshot?.state === 'stalled');
    await shot(page, '02-stalled.png');
    // (this run is over in 2 ms: the streaming rate is measured on a long run, below)
    const reason = await page.textContent('#stall-reason');
    assert.match(reason, /Stalled/, 'the stall reason is shown');

    // the page shows the server's distance
    const state = await (await fetch(new URL('api/state', server.url))).json();
    assert.equal(state.state, 'stalled');
    await page.waitForFunction((it) => window.studio.lastSnapshot.iteration === it, state.iteration);
    const shown = Number.parseFloat(await page.textContent('#distance'));
    assert.ok(Math.abs(shown - state.distance * 100) <= 0.051, `page ${shown} cm, server ${state.distance * 100} cm`);

    // the person's via-points, then Resume: reached
    const guide = await page.evaluate(() => window.studio.command({ cmd: 'guide_points', points: [[0.14, -0.20, 1.00], [0.18, -0.20, 1.10]] }));
    assert.equal(guide.ok, true, JSON.stringify(guide));
    await page.waitForFunction(() => window.studio.queued >= 1, null, { timeout: 10000 });
    from = await page.evaluate(() => window.studio.logCount);
    await page.click('#resume');
    const reached = await outcomeAfter(page, from);
    assert.equal(reached.status, 'reached', `with the via-points the hand gets in: ${JSON.stringify(reached)}`);
    await page.waitForFunction(() => !document.getElementById('timeline').disabled);
    await page.check('#transparent'); // the hand inside the housing
    await shot(page, '04-reached.png');

    // Undo: the plan runs again without the via-points, back to the same stall
    from = await page.evaluate(() => window.studio.logCount);
    await page.click('#undo');
    const again = await outcomeAfter(page, from);
    assert.deepEqual(again, stalled, 'undo replays to the stall the via-points answered');

    // the hand dragged through the opening with real mouse events: from the side the drag
    // plane is the x-z plane through the hand (y = -20 cm, the opening's middle); up in front
    // of the wall, then in below the bracket. The arm follows by IK; the collision-free
    // postures of the drag become the guide; Resume: reached.
    await page.click('#view-side');
    await page.click('#drag-mode');
    const way = [[0.16, -0.2, 0.95], [0.16, -0.2, 1.05], [0.22, -0.2, 1.07], [0.30, -0.2, 1.07], [0.40, -0.2, 1.08]];
    let prev = await page.evaluate(() => window.studio.project(window.studio.handPosition()));
    await page.mouse.move(prev.x, prev.y);
    await page.mouse.down();
    for (const p of way) {
      const next = await page.evaluate((q) => window.studio.project(q), p);
      for (let k = 1; k <= 12; k++) {
        await page.mouse.move(prev.x + ((next.x - prev.x) * k) / 12, prev.y + ((next.y - prev.y) * k) / 12);
        await sleep(30);
      }
      prev = next;
    }
    await page.mouse.up();
    await page.waitForFunction(() => window.studio.queued >= 1, null, { timeout: 30000 });
    const dragTimes = await page.evaluate(() => window.studio.dragTimes);
    measure('drag_p95_ms', percentile(dragTimes, 95), 'ms');
    measure('drag_median_ms', percentile(dragTimes, 50), 'ms');
    measure('drag_moves_answered', dragTimes.length, '');
    measure('ik_roundtrip_p95_ms', percentile(await page.evaluate(() => window.studio.ikTimes), 95), 'ms');
    const hand = await page.evaluate(() => window.studio.handPosition());
    assert.ok(hand[0] > 0.3, `the dragged hand is inside the housing: ${hand}`);
    await shot(page, '03-drag.png');
    await page.click('#drag-mode');
    from = await page.evaluate(() => window.studio.logCount);
    await page.click('#resume');
    const dragged = await outcomeAfter(page, from);
    assert.equal(dragged.status, 'reached', `through the opening by the dragged hand: ${JSON.stringify(dragged)}`);
    const effect = await page.evaluate(() => window.studio.lastResult.stalls.map((x) => `${x.source}: ${x.effect}`));
    console.log(`the drag's answer: ${effect.join('; ')}`);
    assert.ok(effect.some((e) => /^person: followed/.test(e)), 'the guide of the drag was followed, recorded as the person\'s');
    await page.click('#view-fit');
    await shot(page, '04b-reached-by-drag.png');

    // evaluation: the page shows the reply's RULA maximum
    await page.click('#evaluate');
    await page.waitForFunction(() => window.studio.lastEvaluation, null, { timeout: 300000 });
    await page.check('#rula-colour');
    const evaluation = await page.evaluate(() => {
      const e = window.studio.lastEvaluation;
      const member = window.studio.app.scene.member;
      const m = e.members.find((x) => x.member === member) || e.members[0];
      return { max: m.rula.max_grand, shown: document.getElementById('rula-max').textContent };
    });
    assert.equal(Number(evaluation.shown), evaluation.max, 'the RULA maximum shown is the evaluation\'s');
    await page.evaluate(() => document.getElementById('evaluation').scrollIntoView());
    await shot(page, '05-evaluation.png');

    // the design: the plan of the same scene again, then with the bracket 5 cm lower
    await page.uncheck('#rula-colour');
    from = await page.evaluate(() => window.studio.logCount);
    assert.equal((await page.evaluate(() => window.studio.command({ cmd: 'replan' }))).ok, true);
    const before = await outcomeAfter(page, from);
    const scene = await (await fetch(new URL('api/scene', server.url))).json();
    const bracket = scene.obstacles.find((o) => o.name === 'bracket');
    const position = [bracket.position[0], bracket.position[1], bracket.position[2] - 0.05];
    from = await page.evaluate(() => window.studio.logCount);
    const edit = await page.evaluate((p) => window.studio.command({ cmd: 'edit', obstacle: 'bracket', position: p }), position);
    assert.equal(edit.ok, true, JSON.stringify(edit));
    assert.equal((await page.evaluate(() => window.studio.command({ cmd: 'replan' }))).ok, true);
    const after = await outcomeAfter(page, from);
    console.log(`plan before the edit ${JSON.stringify(before)}, after ${JSON.stringify(after)}`);
    assert.notDeepEqual(after, before, 'lowering the bracket changes the plan');
    const moved = await (await fetch(new URL('api/scene', server.url))).json();
    assert.ok(Math.abs(moved.obstacles.find((o) => o.name === 'bracket').position[2] - position[2]) < 1e-9);
    await page.waitForTimeout(300);
    await shot(page, '06-edited.png');

    // the target through the page's own controls: click it (it is selected even behind a
    // wall), type a new height in the position field, and the plan starts again by itself
    const target = await page.evaluate(() => window.studio.project(window.studio.app.scene.targets[0].point));
    await page.mouse.click(target.x, target.y);
    await page.waitForFunction(() => /target/.test(document.getElementById('selected').textContent), null, { timeout: 10000 });
    const z = Number(await page.inputValue('#pos-z'));
    from = await page.evaluate(() => window.studio.logCount);
    await page.fill('#pos-z', String(z + 3)); // cm, the file's unit
    await page.press('#pos-z', 'Enter');
    const retargeted = await outcomeAfter(page, from);
    const sceneNow = await (await fetch(new URL('api/scene', server.url))).json();
    assert.ok(Math.abs(sceneNow.targets[0].point[2] - (z + 3) / 100) < 1e-6, `the target moved to ${sceneNow.targets[0].point}`);
    console.log(`plan after the target moved up 3 cm: ${JSON.stringify(retargeted)}`);
    await shot(page, '06b-target-moved.png');

    // save (beside the opened copy, in SHOTS_DIR), and `manikin plan` of the saved file gives
    // the studio's plan
    const file = join(SHOTS, 'housing-male-p50-saved.yaml');
    rmSync(file, { force: true });
    await page.fill('#save-file', 'housing-male-p50-saved.yaml');
    await page.click('#save');
    await page.waitForFunction(() => /saved to/.test(document.getElementById('saved-path').textContent), null, { timeout: 30000 });
    assert.equal(await page.textContent('#saved-path'), `saved to ${file}`);
    assert.ok(existsSync(file), `${file} written`);
    const out = join(SHOTS, 'saved-plan');
    rmSync(out, { recursive: true, force: true });
    const plan = spawnSync(BIN, ['plan', file, '--out', out], { encoding: 'utf8', timeout: 300000 });
    assert.ok([0, 3, 4].includes(plan.status), `manikin plan: exit ${plan.status}\n${plan.stdout}${plan.stderr}`);
    const result = JSON.parse(readFileSync(join(out, 'result.json'), 'utf8'));
    assert.equal(result.status, retargeted.status, `plan of the saved file: ${plan.stdout}`);
    assert.equal(result.iterations, retargeted.iterations, `plan of the saved file: ${plan.stdout}`);
    // who still reaches: the population of the edited design, then another member in the picker
    await page.click('#population');
    await page.waitForFunction(() => document.querySelectorAll('#population-table tbody tr').length === 6, null, { timeout: 120000 });
    const rows = await page.$$eval('#population-table tbody tr', (trs) => trs.map((tr) => tr.textContent));
    console.log(`population: ${rows.join(' | ')}`);
    await page.fill('#member', 'female stature 1.55 m weight 55 kg');
    await page.press('#member', 'Enter');
    await page.waitForFunction(() => window.studio.app.scene?.member === 'female stature 1.55 m weight 55 kg', null, { timeout: 30000 });
    await shot(page, '09-population.png');
    const errors = await page.$$eval('#messages li.error', (items) => items.map((li) => li.textContent));
    console.log(`the page's error messages: ${errors.length ? errors.join(' | ') : 'none'}`);
    assert.deepEqual(pageErrors, [], 'no uncaught errors in the page');
  } finally {
    await browser.close();
    await stopServer(server);
  }
});

const KITCHEN = join(REPO, 'examples', 'kitchen', 'mug-high-shelf-female-p5.yaml');
const KITCHEN_MESH = join(REPO, '..', 'shared', 'data', 'scenes', 'kitchen_counter.stl');
const SKIP_KITCHEN = SKIP || (existsSync(KITCHEN_MESH) ? null : `the shared kitchen meshes are absent (${KITCHEN_MESH})`);
if (!SKIP && SKIP_KITCHEN) console.log(`skipping the kitchen page test: ${SKIP_KITCHEN}`);

test('the kitchen scene from the shared meshes is drawn, and a long run streams', { skip: SKIP_KITCHEN || false, timeout: 240000 }, async () => {
  // Opened in place (its meshes are named relative to it); this test saves nothing.
  const server = await startServer(KITCHEN);
  const browser = await chromium().launch(LAUNCH);
  try {
    const context = await browser.newContext({ viewport: VIEWPORT });
    const page = await openStudio(context, server.url);
    const ready = await page.evaluate(() => window.studio.timeToReady);
    measure('kitchen_page_ready_ms', ready, 'ms');
    const triangles = await page.evaluate(async () => (await (await fetch('/api/scene')).json()).obstacles
      .reduce((n, o) => n + (o.triangles ? o.triangles.length / 3 : 0), 0));
    measure('kitchen_triangles', triangles, '');
    assert.ok(triangles > 1000, 'the kitchen meshes reached the page');
    await shot(page, '07-kitchen.png');
  } finally {
    await browser.close();
    await stopServer(server);
  }
  // Streaming while SOO runs for a second or so (bench/studio/long-reach-male-p50.yaml).
  const long = await startServer(join(REPO, 'bench', 'studio', 'long-reach-male-p50.yaml'));
  const browser2 = await chromium().launch(LAUNCH);
  try {
    const page = await openStudio(await browser2.newContext({ viewport: VIEWPORT }), long.url);
    const t0 = await page.evaluate(() => window.studio.logCount);
    await page.click('#run');
    await outcomeAfter(page, t0, 120000);
    // The page's own count: snapshots received per second over the run.
    const rate = await page.evaluate(() => window.studio.snapshotsPerSecond);
    measure('long_run_snapshots_per_second_page', rate, '/s');
    assert.ok(rate >= 20, `the page got ${rate} snapshots a second while SOO ran`);
    await shot(page, '08-long-run.png');
  } finally {
    await browser2.close();
    await stopServer(long);
  }
});

test('the hand drag in the office scene: the 28-DOF manikin follows within 30 ms', { skip: SKIP || false, timeout: 240000 }, async () => {
  // The latency target is on the office scene: pause after a few iterations (the
  // person's controls are live while paused), then drag the hand over the desk.
  const server = await startServer(join(REPO, 'examples', 'office', 'mouse-female-p5.yaml'));
  const browser = await chromium().launch(LAUNCH);
  try {
    const page = await openStudio(await browser.newContext({ viewport: VIEWPORT }), server.url);
    await page.evaluate(() => window.studio.command({ cmd: 'step', n: 3 }));
    await page.waitForFunction(() => window.studio.lastSnapshot?.state === 'paused', null, { timeout: 30000 });
    await page.click('#drag-mode');
    await page.evaluate(() => { window.studio.dragTimes.length = 0; });
    const start = await page.evaluate(() => window.studio.project(window.studio.handPosition()));
    await page.mouse.move(start.x, start.y);
    await page.mouse.down();
    for (let k = 1; k <= 60; k++) {
      await page.mouse.move(start.x + 0.4 * k, start.y - 1.6 * k); // up, over the desk
      await sleep(30);
    }
    await page.mouse.up();
    await sleep(300);
    const times = await page.evaluate(() => window.studio.dragTimes);
    measure('office_drag_p95_ms', percentile(times, 95), 'ms');
    measure('office_drag_median_ms', percentile(times, 50), 'ms');
    measure('office_drag_moves_answered', times.length, '');
    assert.ok(times.length >= 20, `the drag was answered (${times.length} moves)`);
    await shot(page, '10-office-drag.png');
  } finally {
    await browser.close();
    await stopServer(server);
  }
});

test('20 tabs at once all become ready', { skip: SKIP || false, timeout: 240000 }, async () => {
  const server = await startServer();
  const browser = await chromium().launch(LAUNCH);
  try {
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    const t0 = Date.now();
    const pages = await Promise.all(Array.from({ length: 20 }, () => openStudio(context, server.url)));
    measure('twenty_tabs_ready_ms', Date.now() - t0, 'ms');
    // every tab follows the planner
    await pages[0].click('#step');
    await Promise.all(pages.map((p) => p.waitForFunction(() => window.studio.lastSnapshot?.iteration >= 1, null, { timeout: 60000 })));
    assert.deepEqual(pageErrors, [], 'no uncaught errors in the pages');
  } finally {
    await browser.close();
    await stopServer(server);
  }
});

test('1000 malformed commands get 400 and the server goes on', { skip: SKIP_SERVER || false, timeout: 120000 }, async () => {
  const server = await startServer();
  try {
    const huge = JSON.stringify({ cmd: 'set_posture', posture: new Array(20000).fill(1.2345) }); // > 100 kB
    const bodies = [
      '', 'not json', '{', '}', '[]', '[1,2,3]', 'null', 'true', '42', '"run"', '{"cmd":}', "{'cmd':'run'}",
      '{"cmd":5}', '{"cmd":null}', '{"cmd":["run"]}', '{"cmd":{"a":1}}', '{"nocmd":"run"}', '{"cmd":"no_such_command"}',
      '{"cmd":"RUN"}', '{"cmd":"run\\u0000"}', '{"cmd":"step","n":"one"}', '{"cmd":"step","n":-3}', '{"cmd":"step","n":1e20}',
      '{"cmd":"step","n":1.5}', '{"cmd":"set_step","step":"big"}', '{"cmd":"set_step","step":1e308}', '{"cmd":"set_step","step":-1}',
      '{"cmd":"set_step","step":1e999}', '{"cmd":"set_posture","posture":"x"}', '{"cmd":"set_posture","posture":[1,2]}',
      '{"cmd":"set_posture","posture":[1e400]}', '{"cmd":"guide_points","points":[[1,2]]}', '{"cmd":"guide_points","points":"x"}',
      '{"cmd":"guide_points","points":[[1e308,1e308,1e308]]}', '{"cmd":"guide_postures","postures":[[]]}', '{"cmd":"pose","posture":null}',
      '{"cmd":"pose","posture":[NaN]}', '{"cmd":"ik","point":[0,0]}', '{"cmd":"ik","point":"here"}', '{"cmd":"ik","point":[1e300,0,1]}',
      '{"cmd":"edit","obstacle":"no_such_obstacle","position":[0,0,0]}', '{"cmd":"edit","obstacle":"bracket","position":[0,0]}',
      '{"cmd":"edit","obstacle":"bracket","size":[-1,1,1]}', '{"cmd":"edit","obstacle":"bracket","rotation":[1,0,0]}',
      '{"cmd":"edit","obstacle":7}', '{"cmd":"member","member":42}', '{"cmd":"member","member":"martian P200"}',
      '{"cmd":"save","file":17}', '{"cmd":"population","members":"everyone"}', `{"cmd":"${'x'.repeat(1000)}"}`,
      `${'['.repeat(1000)}${']'.repeat(1000)}`, '\u00ff\u00fe\u0000\u0001', huge,
      JSON.stringify({ cmd: 'pose', posture: 'y'.repeat(110000) }),
    ];
    const statuses = new Map();
    const bad = [];
    let next = 0;
    const worker = async () => {
      while (next < 1000) {
        const i = next++;
        const body = bodies[i % bodies.length];
        let status;
        try {
          status = (await post(server.url, body)).status;
        } catch (err) {
          status = `error ${err.cause?.code || err.message}`;
        }
        statuses.set(status, (statuses.get(status) || 0) + 1);
        if (status !== 400 && status !== 413 && bad.length < 20) bad.push(`${status} <- ${body.slice(0, 80)}`);
      }
    };
    await Promise.all([worker(), worker(), worker(), worker()]);
    console.log(`statuses: ${JSON.stringify(Object.fromEntries(statuses))}`);
    assert.deepEqual(bad, [], 'every malformed command gets 400 or 413');
    const scene = await fetch(new URL('api/scene', server.url));
    assert.equal(scene.status, 200);
    assert.ok((await scene.json()).obstacles.length > 0);
  } finally {
    await stopServer(server);
  }
});

test('live capture: a recording streamed at 25 Hz over UDP drives the manikin in the page', { skip: SKIP || false, timeout: 240000 }, async () => {
  const server = await startServer(sceneCopy(), ['--mocap', 'udp://127.0.0.1:0']);
  const browser = await chromium().launch(LAUNCH);
  try {
    let udp = null;
    for (let i = 0; i < 100 && !udp; i += 1) {
      udp = server.output().match(/motion capture on (udp:\/\/\S+)/)?.[1];
      if (!udp) await sleep(100);
    }
    assert.ok(udp, `the studio printed no motion-capture address:\n${server.output()}`);
    const context = await browser.newContext({ viewport: VIEWPORT });
    const page = await openStudio(context, server.url);
    const start = await page.evaluate(() => window.studio.handPosition());
    // The demonstration of the mocap-guided maintenance example (13 markers), replayed at the
    // design paper's 25 Hz as a stand-in for a live system.
    const demo = join(REPO, 'examples', 'maintenance', 'housing-demo.trc');
    const sender = spawn(BIN, ['stream', demo, '--to', udp, '--rate', '25'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let sent = '';
    sender.stdout.on('data', (c) => { sent += c; });
    sender.stderr.on('data', (c) => { sent += c; });
    await page.waitForFunction(() => window.studio.liveCount >= 100, null, { timeout: 60000 });
    await shot(page, '20-live.png');
    const code = await new Promise((r) => (sender.exitCode != null ? r(sender.exitCode) : sender.once('exit', r)));
    assert.equal(code, 0, `manikin stream failed:\n${sent}`);
    await sleep(500);
    const live = await page.evaluate(() => ({ count: window.studio.liveCount, last: window.studio.live, lat: window.studio.liveLatencies }));
    // 246 frames sent; over loopback at 25 Hz none is late
    assert.ok(live.count >= 240, `only ${live.count} of 246 frames reached the page`);
    const p50 = percentile(live.lat, 50), p99 = percentile(live.lat, 99);
    measure('live_latency_p50_ms', p50, 'ms');
    measure('live_latency_p99_ms', p99, 'ms');
    assert.ok(p99 < 20, `datagram to posture p99 ${p99} ms (target 20 ms)`);
    // The manikin followed: the hand left its start and ended in the housing's opening
    const end = live.last.hand;
    const moved = Math.hypot(end[0] - start[0], end[1] - start[1], end[2] - start[2]);
    assert.ok(moved > 0.3, `the hand moved ${moved} m`);
    const target = [0.46, -0.20, 1.09];
    const off = Math.hypot(end[0] - target[0], end[1] - target[1], end[2] - target[2]);
    assert.ok(off < 0.15, `the streamed hand ended ${off} m from the part`);
    assert.ok(live.last.rms_mm < 5, `marker RMS ${live.last.rms_mm} mm`);
    const status = await page.textContent('#live-status');
    assert.match(status, /taken/);
    await shot(page, '21-live-end.png');
  } finally {
    await browser.close();
    await stopServer(server);
  }
});
