// Browser test of the studio page: Playwright (npm playwright-core from the repository's node_modules) driving
// Debian's chromium headless (WebGL through SwiftShader) against a `garmentgen serve` started on a
// free port. Uploads a drawn picture, waits for the job, checks the canvas shows the garment in
// every view mode, pulls the cloth (vertices move, then settle; frames per second measured), and
// downloads and validates the GLB. Fails (never skips) when chromium or playwright are missing.
//
// usage: node studio_browser.mjs GARMENTGEN TOOLS_DIR WEB_ROOT [OUT_DIR]
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const [garmentgen, toolsDir, webRoot, outArg] = process.argv.slice(2);
if (!garmentgen || !toolsDir || !webRoot) {
  console.error('usage: node studio_browser.mjs GARMENTGEN TOOLS_DIR WEB_ROOT [OUT_DIR]');
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(toolsDir), 'package.json'));
let chromium;
try {
  ({ chromium } = require('playwright-core'));
} catch (e) {
  console.error(`FAIL: playwright-core is not installed in ${path.dirname(path.resolve(toolsDir))}/node_modules (make deps)`);
  process.exit(1);
}
const chromiumPath = '/usr/bin/chromium';
if (!fs.existsSync(chromiumPath)) {
  console.error(`FAIL: ${chromiumPath} is missing (apt-get install chromium; make deps)`);
  process.exit(1);
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'gg-studio-'));
const out = outArg ? path.resolve(outArg) : tmp;
fs.mkdirSync(out, { recursive: true });
const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
};
const measurements = {};

// A drawn picture (small: the test must stay fast).
const picture = path.join(tmp, 'shirt.png');
execFileSync(garmentgen, ['example-image', 'tshirt', '--height', '200', '--out', picture]);

// The server, on a free port; its first line names the address.
const server = spawn(garmentgen, ['serve', '--port', '0', '--workspace', path.join(tmp, 'ws'), '--web-root', webRoot],
  { stdio: ['ignore', 'pipe', 'pipe'] });
let serverLog = '';
const base = await new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error(`server did not start: ${serverLog}`)), 20000);
  const onData = (d) => {
    serverLog += d;
    const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(serverLog);
    if (m) { clearTimeout(timer); resolve(`http://127.0.0.1:${m[1]}`); }
  };
  server.stderr.on('data', onData);
  server.stdout.on('data', onData);
  server.on('exit', (code) => reject(new Error(`server exited (${code}): ${serverLog}`)));
});

let context;
const deadline = setTimeout(() => {
  console.error('FAIL: the browser test took longer than 280 s (the job fits a body and drapes on it)');
  server.kill('SIGTERM');
  process.exit(1);
}, 280000);

try {
  context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
    executablePath: chromiumPath,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1280, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = context.pages()[0] || await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  await page.goto(base + '/');
  await page.waitForSelector('button.template[data-template="tshirt"]');
  check(await page.evaluate(() => window.studio.webgl), 'WebGL context created');

  // Upload the picture, choose the template, few iterations.
  await page.setInputFiles('#image-input', picture);
  await page.click('button.template[data-template="tshirt"]');
  await page.click('details summary');
  await page.fill('#opt-json', '{"iterations": 30, "texture_size": 256}');
  const t0 = Date.now();
  await page.click('#generate');
  await page.waitForFunction(() => window.studio.status === 'running', null, { timeout: 20000 });
  await page.waitForFunction(() => ['done', 'failed'].includes(window.studio.status), null, { timeout: 180000 });
  measurements.job_s = (Date.now() - t0) / 1000;
  check(await page.evaluate(() => window.studio.status) === 'done', `job done (${measurements.job_s.toFixed(1)} s)`);
  check(!(await page.isVisible('#job-error')), 'no job error shown');
  await page.waitForFunction(() => window.studio.meshLoaded, null, { timeout: 20000 });

  // Non-blank canvas: pixels that differ from the background, and a signature per view mode.
  const canvasStats = () => page.evaluate(async () => {
    const before = window.studio.framesRendered;
    while (window.studio.framesRendered < before + 3) await new Promise((r) => requestAnimationFrame(r));
    const c = document.getElementById('viewer');
    const g = document.createElement('canvas');
    g.width = c.width; g.height = c.height;
    const ctx = g.getContext('2d');
    ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, g.width, g.height).data;
    let fg = 0, sum = 0;
    for (let i = 0; i < d.length; i += 4) {
      const diff = Math.abs(d[i] - 0xdf) + Math.abs(d[i + 1] - 0xe4) + Math.abs(d[i + 2] - 0xea);
      if (diff > 40) { fg++; sum += d[i] + 2 * d[i + 1] + 3 * d[i + 2]; }
    }
    return { fraction: fg / (d.length / 4), mean: fg ? sum / fg : 0 };
  });
  const modes = {};
  for (const mode of ['textured', 'wireframe', 'quality']) {
    await page.click(`button.mode[data-mode="${mode}"]`);
    modes[mode] = await canvasStats();
    await page.locator('#viewer').screenshot({ path: path.join(out, `studio_${mode}.png`) });
    check(modes[mode].fraction > 0.02, `${mode}: garment covers ${(100 * modes[mode].fraction).toFixed(1)}% of the canvas`);
  }
  check(Math.abs(modes.textured.mean - modes.quality.mean) > 5 && Math.abs(modes.wireframe.fraction - modes.textured.fraction) > 0.01,
    'view modes draw differently');
  await page.click('button.mode[data-mode="textured"]');
  await page.check('#show-guide');
  const withGuide = await canvasStats();
  check(withGuide.fraction > modes.textured.fraction, 'the guide overlay adds to the picture');
  await page.uncheck('#show-guide');
  check(await page.evaluate(() => document.getElementById('input-image').naturalWidth > 0), 'input picture shown');

  // Touch the cloth.
  await page.click('#touch');
  await page.waitForFunction(() => window.studio.cloth && window.studio.cloth.framesReceived > 10, null, { timeout: 20000 });
  const rate = await page.evaluate(async () => {
    const c = window.studio.cloth;
    const r0 = c.framesReceived, d0 = c.framesRendered, t = performance.now();
    await new Promise((r) => setTimeout(r, 3000));
    const s = (performance.now() - t) / 1000;
    return { received: (c.framesReceived - r0) / s, rendered: (c.framesRendered - d0) / s, vertices: c.vertices };
  });
  // The server's own step time over the same seconds tells the simulation's speed from the
  // machine's load (the page, its software GL and other programs share the CPU with it).
  rate.server = await page.evaluate(async () => (await fetch(`/api/cloth/${window.studio.cloth.session}`)).json());
  measurements.cloth = rate;
  console.log(`info server: ${rate.server.frames} frames stepped, ${rate.server.mean_step_ms.toFixed(1)} ms mean step`);
  check(rate.received >= 30, `cloth frames received: ${rate.received.toFixed(1)}/s for ${rate.vertices} vertices`);
  // Drawing speed depends on the GL: headless chromium renders with SwiftShader (software) on the
  // CPU the simulation shares, so it is reported, not held to the budget.
  console.log(`info cloth frames drawn: ${rate.rendered.toFixed(1)}/s (software GL)`);
  check(rate.rendered > 0, 'cloth frames drawn');

  // Let the drape settle, then grab a vertex low on the front and pull it sideways.
  const calm = (fraction) => window.studio.cloth.moving >= 0 && window.studio.cloth.moving <= fraction * window.studio.cloth.vertices;
  await page.waitForFunction(calm, 0.02, { timeout: 10000 }).catch(() => {});
  const pick = await page.evaluate(() => {
    const p = window.studio.clothPositions();
    let ymin = Infinity, ymax = -Infinity, zmax = -Infinity;
    for (let i = 0; i < p.length; i += 3) { ymin = Math.min(ymin, p[i + 1]); ymax = Math.max(ymax, p[i + 1]); zmax = Math.max(zmax, p[i + 2]); }
    // Front vertex at a quarter of the height, near the middle.
    let best = -1, bestScore = Infinity;
    const yt = ymin + 0.3 * (ymax - ymin);
    for (let i = 0; i < p.length; i += 3) {
      const score = Math.abs(p[i + 1] - yt) + Math.abs(p[i]) + 2 * (zmax - p[i + 2]);
      if (score < bestScore) { bestScore = score; best = i / 3; }
    }
    return { vertex: best, screen: window.studio.screenOf(best), before: p };
  });
  await page.mouse.move(pick.screen.x, pick.screen.y);
  await page.mouse.down();
  for (let k = 1; k <= 20; ++k) {
    await page.mouse.move(pick.screen.x + 8 * k, pick.screen.y - 3 * k);
    await page.waitForTimeout(30);
  }
  await page.waitForTimeout(700);
  const pulled = await page.evaluate((before) => {
    const p = window.studio.clothPositions();
    let max = 0, moved = 0;
    for (let i = 0; i < p.length; i += 3) {
      const d = Math.hypot(p[i] - before[i], p[i + 1] - before[i + 1], p[i + 2] - before[i + 2]);
      max = Math.max(max, d);
      if (d > 0.01) moved++;
    }
    return { max, moved, grabbed: window.studio.cloth.moving };
  }, pick.before);
  measurements.pulled = pulled;
  check(pulled.max > 0.05 && pulled.moved > 10, `pulling moved ${pulled.moved} vertices (up to ${(100 * pulled.max).toFixed(1)} cm)`);
  await page.mouse.up();
  const tRelease = Date.now();
  const settled = await page.waitForFunction(calm, 0.02, { timeout: 20000 }).then(() => true, () => false);
  measurements.settle_s = (Date.now() - tRelease) / 1000;
  check(settled, `the cloth settles after release: fewer than 2% of the vertices still move (${measurements.settle_s.toFixed(1)} s)`);
  await page.locator('#viewer').screenshot({ path: path.join(out, 'studio_cloth.png') });
  await page.click('#touch');

  // Download the GLB and validate it.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#downloads a[download="garment.glb"]')]);
  const glb = path.join(out, 'downloaded.glb');
  await download.saveAs(glb);
  let valid = false;
  try {
    const report = execFileSync('node', [path.join(toolsDir, 'validate_gltf.mjs'), glb], { encoding: 'utf8' });
    valid = /numErrors=0\b/.test(report);
    console.log(report.trim().split('\n')[0]);
  } catch (e) {
    console.log(String(e.stdout || e));
  }
  check(valid, 'downloaded GLB is valid glTF');
  check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''}`);
} catch (e) {
  check(false, `unexpected: ${e.stack || e}`);
} finally {
  clearTimeout(deadline);
  if (context) await context.close();
  server.kill('SIGTERM');
}
fs.writeFileSync(path.join(out, 'studio_browser.json'), JSON.stringify(measurements, null, 2));
console.log(JSON.stringify(measurements));
if (failures.length) {
  console.error(`FAIL: ${failures.length} check(s) failed\n${serverLog.slice(-2000)}`);
  process.exit(1);
}
console.log('all browser checks passed');
