// Drives a page of web/page/ in Debian's Chromium, headless, through
// puppeteer-core (which downloads no browser): serves web/ and a work folder
// on 127.0.0.1, opens the page, calls its window.ossRun() and writes what it
// returns into the work folder.
//
//   node web/run_page.mjs --work DIR [--page 'page/index.html?module=parity' (under web/)] [--screenshot OUT.png]
//        [--width W --height H] [--chromium /usr/bin/chromium] [--timeout S]
//
// The page reads DIR/config.json (as /work/config.json). ossRun() returns
// { outputs: {name: base64 of float32 data}, report: {...} }: each output goes
// to DIR/out/NAME.f32 and the report to DIR/out/report.json.
// Exit status: 0 done; 1 the page failed (its error printed); 77 Chromium
// could not start (the reason printed), so that a test can be skipped.
import { createServer } from 'node:http';
import { mkdtempSync, mkdirSync, readFileSync, rmSync, writeFileSync, existsSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';

const WEB = dirname(fileURLToPath(import.meta.url));

function parseArgs(argv) {
  const a = { page: 'page/index.html?module=parity', chromium: '/usr/bin/chromium', width: 960, height: 640, timeout: 300 };
  for (let i = 0; i < argv.length; ++i) {
    const k = argv[i];
    const v = () => { if (i + 1 >= argv.length) throw new Error(`${k} needs a value`); return argv[++i]; };
    if (k === '--work') a.work = resolve(v());
    else if (k === '--page') a.page = v();
    else if (k === '--screenshot') a.screenshot = resolve(v());
    else if (k === '--chromium') a.chromium = v();
    else if (k === '--width') a.width = Number(v());
    else if (k === '--height') a.height = Number(v());
    else if (k === '--timeout') a.timeout = Number(v());
    else throw new Error(`unknown option ${k}`);
  }
  if (!a.work) throw new Error('--work DIR is required');
  return a;
}

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json',
  '.glb': 'model/gltf-binary', '.f32': 'application/octet-stream', '.png': 'image/png' };

// Static files: /work/... from the work folder, everything else from web/.
function serve(work) {
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const [root, rel] = path.startsWith('/work/') ? [work, path.slice(6)] : [WEB, path.slice(1)];
    const file = normalize(join(root, rel));
    if (!(file + sep).startsWith(root + sep) || !existsSync(file) || !statSync(file).isFile()) {
      res.writeHead(404).end(`not found: ${path}`);
      return;
    }
    res.writeHead(200, { 'Content-Type': TYPES[extname(file)] || 'application/octet-stream', 'Cache-Control': 'no-store' });
    res.end(readFileSync(file));
  });
  return new Promise((ok) => server.listen(0, '127.0.0.1', () => ok(server)));
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (!existsSync(args.chromium)) {
    console.log(`run_page: SKIP: no Chromium at ${args.chromium} (make deps installs Debian's chromium)`);
    process.exit(77);
  }
  const server = await serve(args.work);
  const url = `http://127.0.0.1:${server.address().port}/${args.page}`;
  const profile = mkdtempSync(join(tmpdir(), 'oss-chromium-'));
  let browser;
  const t0 = performance.now();
  try {
    browser = await puppeteer.launch({
      executablePath: args.chromium,
      headless: true,
      userDataDir: profile,
      // WebGL 2 on ANGLE over SwiftShader (no GPU here); root needs --no-sandbox; the
      // background services are off so that nothing reaches for the network.
      args: ['--headless=new', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--no-sandbox',
        '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
        '--disable-default-apps', '--mute-audio', `--window-size=${args.width},${args.height}`],
      defaultViewport: { width: args.width, height: args.height, deviceScaleFactor: 1 },
      timeout: 60000,
    });
  } catch (e) {
    console.log(`run_page: SKIP: Chromium (${args.chromium}) did not start: ${String(e.message).split('\n')[0]}`);
    server.close();
    rmSync(profile, { recursive: true, force: true });
    process.exit(77);
  }
  const startS = (performance.now() - t0) / 1000;
  let status = 0;
  try {
    const page = await browser.newPage();
    const consoleErrors = [];
    page.on('console', (m) => {
      console.log(`page: ${m.text()}`);
      if (m.type() === 'error') consoleErrors.push(m.text());
    });
    page.on('pageerror', (e) => console.log(`page error: ${e.message}`));
    page.setDefaultTimeout(args.timeout * 1000);
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => typeof window.ossRun === 'function' || window.ossLoadError);
    const loadError = await page.evaluate(() => window.ossLoadError || null);
    if (loadError) throw new Error(`the page did not load: ${loadError}`);
    const result = await page.evaluate(() => window.ossRun());
    const out = join(args.work, 'out');
    mkdirSync(out, { recursive: true });
    for (const [name, b64] of Object.entries(result.outputs || {}))
      writeFileSync(join(out, `${name}.f32`), Buffer.from(b64, 'base64'));
    const report = { ...result.report, browser: await browser.version(), chromium_start_s: startS,
      console_errors: consoleErrors };
    writeFileSync(join(out, 'report.json'), JSON.stringify(report, null, 1));
    if (args.screenshot) {
      mkdirSync(dirname(args.screenshot), { recursive: true });
      const el = await page.$('#view');
      await (el || page).screenshot({ path: args.screenshot });
    }
    const errors = [...((result.report && result.report.errors) || []), ...consoleErrors];
    if (errors.length) {
      console.log(`run_page: the page reported errors:\n${errors.join('\n')}`);
      status = 1;
    }
  } catch (e) {
    console.log(`run_page: error: ${e.stack || e}`);
    status = 1;
  } finally {
    await browser.close();
    server.close();
    rmSync(profile, { recursive: true, force: true });
  }
  process.exit(status);
}

main().catch((e) => { console.log(`run_page: error: ${e.stack || e}`); process.exit(1); });
