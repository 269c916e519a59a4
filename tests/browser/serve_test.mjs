// The real-browser test of gridlight serve: Debian's chromium, driven by
// playwright-core, against the page the binary serves.
//
//   node tests/browser/serve_test.mjs --gridlight build/gridlight --out DIR
//        [--scene FILE --data-root DIR] [--bench N]
//
// Test (default, the built-in demo): open the page, wait for the first
// frame, drag to rotate, move an opacity point, check that the page's image
// changes each time and that the edit re-composited; save the scene on the
// server and check that `gridlight render` of it writes the very PNG the
// page shows; ask for a path outside the data root and check the page shows
// the refusal; save a screenshot to DIR/page.png.
// Bench (--bench N): N transfer-function edits and N drag steps, timed in
// the page from request to decoded image, with the server's render and
// encode times; prints a JSON summary and writes DIR/bench.json.
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

function args() {
  const a = { gridlight: 'build/gridlight', out: 'out/browser-test', scene: 'demo', dataRoot: null, bench: 0 };
  const v = process.argv.slice(2);
  for (let i = 0; i < v.length; i++) {
    if (v[i] === '--gridlight') a.gridlight = v[++i];
    else if (v[i] === '--out') a.out = v[++i];
    else if (v[i] === '--scene') a.scene = v[++i];
    else if (v[i] === '--data-root') a.dataRoot = v[++i];
    else if (v[i] === '--bench') a.bench = parseInt(v[++i], 10);
    else throw new Error('unknown argument ' + v[i]);
  }
  return a;
}

function fail(msg) {
  console.error('FAIL: ' + msg);
  process.exitCode = 1;
  throw new Error(msg);
}

function check(cond, msg) {
  if (!cond) fail(msg);
  console.log('ok: ' + msg);
}

// Starts `gridlight serve` on a free port; resolves with {proc, url}.
function startServer(a, root) {
  return new Promise((resolve, reject) => {
    const proc = spawn(a.gridlight, ['serve', a.scene, '--port', '0', '--data-root', root, '-q'], {
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    let out = '';
    const timer = setTimeout(() => reject(new Error('gridlight serve printed no URL in 60 s')), 60000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/open (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ proc, url: m[1] }); }
    });
    proc.on('exit', (code) => reject(new Error('gridlight serve exited with ' + code)));
  });
}

async function waitFrame(page, after, timeout = 60000) {
  await page.waitForFunction((n) => window.gridlight.ready() && window.gridlight.lastFullId() > n, after, { timeout });
  return page.evaluate(() => ({ id: window.gridlight.lastFullId(), png: window.gridlight.lastFullPng() }));
}

async function drag(page, from, to, steps, waitEachStep) {
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let s = 1; s <= steps; s++) {
    await page.mouse.move(from.x + (to.x - from.x) * s / steps, from.y + (to.y - from.y) * s / steps);
    if (waitEachStep) await waitEachStep();
  }
  await page.mouse.up();
}

function median(v) {
  const s = v.filter((x) => x !== null && x !== undefined).sort((p, q) => p - q);
  return s.length ? s[Math.floor((s.length - 1) / 2)] : null;
}

async function main() {
  const a = args();
  fs.rmSync(a.out, { recursive: true, force: true });
  fs.mkdirSync(a.out, { recursive: true });
  const root = a.dataRoot || path.join(a.out, 'root');
  fs.mkdirSync(root, { recursive: true });
  const { proc, url } = await startServer(a, root);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1500, height: 1000 } });
    page.on('pageerror', (e) => fail('page error: ' + e.message));
    await page.goto(url);
    let frame = await waitFrame(page, 0);
    check(frame.png && frame.png.length > 100, 'the page shows the first frame');

    if (a.bench) {
      await bench(page, a, frame);
      return;
    }

    // Drag to rotate: previews while dragging, then the full frame.
    const box = await page.locator('#view').boundingBox();
    const centre = { x: box.x + box.width / 2, y: box.y + box.height / 2 };
    const before = frame;
    await drag(page, centre, { x: centre.x + 120, y: centre.y + 40 }, 12);
    frame = await waitFrame(page, before.id);
    check(frame.png !== before.png, 'dragging the view changed the image');
    const frames = await page.evaluate(() => window.gridlight.frames());
    check(frames.some((f) => f.preview), 'the drag showed reduced-size previews');

    // Move an opacity point: a re-composite of the kept lists.
    const rotated = frame;
    const handle = await page.evaluate(() => window.gridlight.opacityHandle(2));
    await drag(page, handle, { x: handle.x + 15, y: handle.y - 60 }, 5);
    frame = await waitFrame(page, rotated.id);
    check(frame.png !== rotated.png, 'moving an opacity point changed the image');
    const last = (await page.evaluate(() => window.gridlight.frames())).pop();
    check(last.mode === 'recomposite', 'the transfer-function edit re-composited (mode ' + last.mode + ')');

    // Save the scene on the server; the CLI renders the same PNG.
    await page.fill('#scene-path', 'saved_scene.json');
    await page.click('#save-scene');
    const saved = path.join(root, 'saved_scene.json');
    for (let i = 0; i < 100 && !fs.existsSync(saved); i++) await page.waitForTimeout(100);
    check(fs.existsSync(saved), 'the page saved its scene into the data root');
    const cliPng = path.join(a.out, 'cli.png');
    execFileSync(a.gridlight, ['render', saved, '-o', cliPng, '-q']);
    const cli = fs.readFileSync(cliPng);
    const shown = Buffer.from(frame.png, 'base64');
    check(cli.equals(shown), 'gridlight render of the saved scene writes the PNG the page shows, byte for byte');

    // A path outside the data root is refused, and the page says so.
    await page.fill('#grid', '../../etc/passwd');
    await page.click('#open');
    await page.waitForSelector('#error:not([hidden])', { timeout: 10000 });
    const err = await page.textContent('#error');
    check(/outside the data root|leaves the data root/.test(err), 'the page shows the refusal: ' + err.trim());

    await page.screenshot({ path: path.join(a.out, 'page.png') });
    console.log('screenshot: ' + path.join(a.out, 'page.png'));
  } finally {
    await browser.close();
    proc.kill('SIGTERM');
  }
}

// Latency from request to decoded image in the page, with the server's part.
async function bench(page, a, frame) {
  const summary = {};
  const tfEdits = [];
  let last = frame.id;
  for (let i = 0; i < a.bench; i++) {
    const h = await page.evaluate(() => window.gridlight.opacityHandle(1));
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    await page.mouse.move(h.x, h.y + (i % 2 ? 6 : -6));
    await page.mouse.up();
    last = (await waitFrame(page, last)).id;
    tfEdits.push((await page.evaluate(() => window.gridlight.frames())).pop());
  }
  const previews = [], fulls = [];
  const box = await page.locator('#view').boundingBox();
  const c = { x: box.x + box.width / 2, y: box.y + box.height / 2 };
  for (let i = 0; i < a.bench; i++) {
    await page.mouse.move(c.x, c.y);
    await page.mouse.down();
    for (let s = 1; s <= 3; s++) {
      const n = (await page.evaluate(() => window.gridlight.frames())).length;
      await page.mouse.move(c.x + 8 * s, c.y + 3 * s);
      await page.waitForFunction((k) => window.gridlight.frames().length > k && window.gridlight.ready(), n);
      previews.push((await page.evaluate(() => window.gridlight.frames())).pop());
    }
    await page.mouse.up();
    last = (await waitFrame(page, last)).id;
    fulls.push((await page.evaluate(() => window.gridlight.frames())).pop());
    if (i === a.bench - 1) summary.last_full_stats = await page.evaluate(() => window.gridlight.lastFullHeader().stats);
    if (i === a.bench - 1) summary.last_full_server_ms = await page.evaluate(() => window.gridlight.lastFullHeader().server_ms);
  }
  const sum = (list) => ({
    n: list.length,
    modes: [...new Set(list.map((f) => f.mode))],
    total_ms: median(list.map((f) => f.total_ms)),
    render_ms: median(list.map((f) => f.render_ms)),
    encode_ms: median(list.map((f) => f.encode_ms)),
    transfer_ms: median(list.map((f) => f.transfer_ms)),
    decode_ms: median(list.map((f) => f.decode_ms)),
    png_bytes: median(list.map((f) => f.png_bytes)),
    raw_bytes: median(list.map((f) => f.raw_bytes)),
  });
  summary.tf_edit = sum(tfEdits);
  summary.view_preview = sum(previews.filter((f) => f.preview));
  summary.view_full = sum(fulls);
  fs.writeFileSync(path.join(a.out, 'bench.json'), JSON.stringify(summary, null, 2) + '\n');
  console.log(JSON.stringify(summary, null, 2));
}

main().catch((e) => {
  console.error(e.stack || String(e));
  process.exitCode = 1;
});
