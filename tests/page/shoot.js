// Opens a viewer page in headless Chromium (software WebGL) through the DevTools protocol and
// takes screenshots. Prints every console message; fails on a console error, an uncaught
// exception, or a page that is not ready in time.
//
// Usage: node --experimental-websocket shoot.js CHROMIUM PAGE.html WIDTH HEIGHT STEP=OUT.png...
// (Node 22 and later have WebSocket without the flag). Each STEP is one of
//   #HASH          go to that URL hash; shot once the page says that state is drawn
//                  (window.dmeshReady equal to the hash)
//   !drag:DX,DY    drag the mouse from the centre by (DX, DY) pixels (orbit)
//   !wheel:DY      turn the mouse wheel at the centre (zoom)
//   !key:CODE:MS   hold a key (KeyW, ...) for MS milliseconds (walk)
//   !click:ID      click the element with that id (reset)
// the actions shot once the page has stopped drawing.
'use strict';
const {spawn} = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');
const {pathToFileURL} = require('url');

const [chromium, page, width, height, ...shots] = process.argv.slice(2);
if (!shots.length) {
  console.error('usage: shoot.js CHROMIUM PAGE.html WIDTH HEIGHT HASH=OUT.png...');
  process.exit(2);
}
const W = Number(width), H = Number(height);
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'dmesh-page-'));
const args = [
  '--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--remote-debugging-port=0', `--user-data-dir=${profile}`, `--window-size=${W},${H}`,
  '--force-device-scale-factor=1', '--hide-scrollbars', '--no-first-run',
  '--no-default-browser-check', '--disable-extensions', '--mute-audio', 'about:blank',
];
const browser = spawn(chromium, args, {stdio: ['ignore', 'ignore', 'pipe']});
let stderr = '';
browser.stderr.on('data', (d) => (stderr += d));

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
let failures = 0;
function problem(text) {
  console.log('error: ' + text);
  ++failures;
}

async function endpoint() {
  const file = path.join(profile, 'DevToolsActivePort');
  for (let i = 0; i < 300; ++i) {
    if (fs.existsSync(file)) {
      const [port, p] = fs.readFileSync(file, 'utf8').split('\n');
      if (p) return `ws://127.0.0.1:${port}${p}`;
    }
    if (browser.exitCode !== null) break;
    await sleep(100);
  }
  throw new Error('Chromium did not start:\n' + stderr.slice(-2000));
}

async function main() {
  const ws = new WebSocket(await endpoint());
  await new Promise((ok, bad) => {
    ws.onopen = ok;
    ws.onerror = () => bad(new Error('cannot connect to Chromium'));
  });
  let next = 1;
  const pending = new Map();
  let session = null;
  ws.onmessage = (ev) => {
    const m = JSON.parse(ev.data);
    if (m.id && pending.has(m.id)) {
      const {ok, bad} = pending.get(m.id);
      pending.delete(m.id);
      if (m.error) bad(new Error(JSON.stringify(m.error)));
      else ok(m.result);
      return;
    }
    if (m.method === 'Runtime.consoleAPICalled') {
      const text = m.params.args.map((a) => a.value ?? a.description ?? '').join(' ');
      console.log(`console.${m.params.type}: ${text}`);
      if (m.params.type === 'error' || m.params.type === 'assert') problem('console: ' + text);
    } else if (m.method === 'Runtime.exceptionThrown') {
      const d = m.params.exceptionDetails;
      problem('exception: ' + (d.exception ? d.exception.description : d.text));
    } else if (m.method === 'Log.entryAdded') {
      const e = m.params.entry;
      console.log(`log.${e.level}: ${e.text} ${e.url || ''}`);
      if (e.level === 'error') problem('log: ' + e.text);
    }
  };
  const send = (method, params = {}, useSession = true) =>
    new Promise((ok, bad) => {
      const id = next++;
      pending.set(id, {ok, bad});
      const msg = {id, method, params};
      if (useSession && session) msg.sessionId = session;
      ws.send(JSON.stringify(msg));
    });
  const {targetId} = await send('Target.createTarget', {url: 'about:blank'}, false);
  ({sessionId: session} = await send('Target.attachToTarget', {targetId, flatten: true}, false));
  await send('Runtime.enable');
  await send('Log.enable');
  await send('Page.enable');
  await send('Emulation.setDeviceMetricsOverride',
             {width: W, height: H, deviceScaleFactor: 1, mobile: false});
  const url = pathToFileURL(path.resolve(page)).href;
  const evaluate = async (expr) =>
    (await send('Runtime.evaluate', {expression: expr, returnByValue: true})).result.value;
  const mouse = (type, x, y, extra = {}) =>
    send('Input.dispatchMouseEvent', {type, x, y, button: 'left', ...extra});
  async function act(action) {
    const [what, a = '', b = ''] = action.split(':');
    const cx = Math.round(W / 2), cy = Math.round(H / 2);
    if (what === 'drag') {
      const [dx, dy] = a.split(',').map(Number);
      await mouse('mouseMoved', cx, cy, {button: 'none'});
      await mouse('mousePressed', cx, cy, {buttons: 1, clickCount: 1});
      for (let i = 1; i <= 10; ++i)
        await mouse('mouseMoved', cx + (dx * i) / 10, cy + (dy * i) / 10, {buttons: 1});
      await mouse('mouseReleased', cx + dx, cy + dy, {buttons: 0, clickCount: 1});
    } else if (what === 'wheel') {
      await mouse('mouseWheel', cx, cy, {button: 'none', deltaX: 0, deltaY: Number(a)});
    } else if (what === 'key') {
      const key = a.replace(/^Key/, '').toLowerCase();
      await send('Input.dispatchKeyEvent', {type: 'keyDown', code: a, key});
      await sleep(Number(b));
      await send('Input.dispatchKeyEvent', {type: 'keyUp', code: a, key});
    } else if (what === 'click') {
      if (!(await evaluate(`!!document.getElementById(${JSON.stringify(a)})`)))
        throw new Error('no element ' + a);
      await evaluate(`document.getElementById(${JSON.stringify(a)}).click()`);
    } else {
      throw new Error('unknown action ' + action);
    }
  }
  let first = true;
  for (const shot of shots) {
    const split = shot.lastIndexOf('=');  // the hash has '=' in it, the file name not
    const hash = shot.slice(0, split), out = shot.slice(split + 1);
    const t0 = Date.now();
    let ready = false;
    if (hash.startsWith('!')) {
      if (first) throw new Error('the first step must be a hash');
      await act(hash.slice(1));
      // Drawn and still: no new frame over two animation frames.
      for (let before = -1; Date.now() - t0 < 40000 && !failures;) {
        await evaluate('new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))');
        const frames = await evaluate('window.dmeshFrames');
        if (frames === before) {
          ready = true;
          break;
        }
        before = frames;
      }
    } else {
      if (first) {
        await send('Page.navigate', {url: url + hash});
        first = false;
      } else {
        await evaluate(`location.hash = ${JSON.stringify(hash)}`);
      }
      while (Date.now() - t0 < 40000 && !failures) {
        if ((await evaluate('window.dmeshReady')) === hash) {
          ready = true;
          break;
        }
        await sleep(50);
      }
    }
    if (!ready) {
      problem(`${hash}: not drawn after ${((Date.now() - t0) / 1000).toFixed(1)} s`);
      break;
    }
    const {data} = await send('Page.captureScreenshot', {format: 'png'});
    fs.writeFileSync(out, Buffer.from(data, 'base64'));
    console.log(`${hash || '(no hash)'}: ${out} (${((Date.now() - t0) / 1000).toFixed(2)} s)`);
  }
  await send('Browser.close', {}, false).catch(() => {});
  ws.close();
}

main()
  .catch((e) => problem(e.message))
  .finally(async () => {
    // Chromium writes into its profile until it has exited.
    const exited = new Promise((r) => (browser.exitCode !== null ? r() : browser.on('exit', r)));
    if (!(await Promise.race([exited.then(() => true), sleep(5000)]))) {
      browser.kill('SIGKILL');
      await exited;
    }
    fs.rmSync(profile, {recursive: true, force: true, maxRetries: 5});
    process.exit(failures ? 1 : 0);
  });
