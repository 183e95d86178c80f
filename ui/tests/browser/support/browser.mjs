// Debian's Chromium, headless, driven by playwright-core; WebGL through SwiftShader (software),
// which is what the tests measure frame rates on. Touch and pen input through the DevTools
// protocol, which makes real pointer events (pointerType touch or pen) as a panel would.
import {chromium} from 'playwright-core';

export const kChromium = process.env.CHROMIUM ?? '/usr/bin/chromium';

export async function launch() {
  return chromium.launch({executablePath: kChromium,
                          args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                                 '--disable-background-networking', '--disable-component-update', '--no-first-run']});
}

// A page the size of the booth's panel (portrait) or the operator's desk (landscape), with touch:
// the customer's (path '/') or the staff's ('/staff'). What the daemon's Content-Security-Policy
// refuses is thrown in the page, so it counts among the page's errors; so does a download.
export async function openStation(browser, url, {orientation = 'portrait', query = '', path = '/'} = {}) {
  const viewport = orientation === 'portrait' ? {width: 1080, height: 1920} : {width: 1920, height: 1080};
  const context = await browser.newContext({viewport, hasTouch: true});
  await context.addInitScript(() => document.addEventListener('securitypolicyviolation', (e) => {
    throw new Error(`the Content-Security-Policy refused ${e.blockedURI || 'inline code'} (${e.violatedDirective}) at ${e.sourceFile}:${e.lineNumber}`);
  }));
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('download', (download) => errors.push(`a file saved into the kiosk's browser: ${download.suggestedFilename()}`));
  const started = Date.now();
  await page.goto(`${url}${path}${query}`);
  await page.waitForSelector('body[data-ready="true"]');
  return {page, context, errors, loadMs: Date.now() - started, cdp: await context.newCDPSession(page)};
}

// A tap at an element's centre (a real touchstart/touchend, so pointerType touch).
export async function tap(page, locator) {
  await locator.scrollIntoViewIfNeeded();
  const box = await locator.boundingBox();
  await page.touchscreen.tap(box.x + box.width / 2, box.y + box.height / 2);
}

// One finger (or pen) along `points` (page pixels), a point every `stepMs`.
export async function drag(cdp, points, {pointerType = 'touch', stepMs = 8} = {}) {
  if (pointerType === 'pen') return penDrag(cdp, points, stepMs);
  const point = ([x, y]) => [{x, y, id: 1, radiusX: 4, radiusY: 4, force: 0.5}];
  await cdp.send('Input.dispatchTouchEvent', {type: 'touchStart', touchPoints: point(points[0])});
  for (const p of points.slice(1)) {
    await cdp.send('Input.dispatchTouchEvent', {type: 'touchMove', touchPoints: point(p)});
    if (stepMs) await new Promise((r) => setTimeout(r, stepMs));
  }
  await cdp.send('Input.dispatchTouchEvent', {type: 'touchEnd', touchPoints: []});
}

async function penDrag(cdp, points, stepMs) {
  const event = (type, [x, y], force) => cdp.send('Input.dispatchMouseEvent',
    {type, x, y, button: 'left', buttons: type === 'mouseReleased' ? 0 : 1, clickCount: 1, pointerType: 'pen', force});
  await event('mousePressed', points[0], 0.6);
  for (const p of points.slice(1)) {
    await event('mouseMoved', p, 0.6);
    if (stepMs) await new Promise((r) => setTimeout(r, stepMs));
  }
  await event('mouseReleased', points.at(-1), 0);
}

// Two fingers moving apart (zoom in) or together, about `centre`.
export async function pinch(cdp, [cx, cy], from, to, steps = 12) {
  const fingers = (d) => [{x: cx - d, y: cy, id: 1}, {x: cx + d, y: cy, id: 2}];
  await cdp.send('Input.dispatchTouchEvent', {type: 'touchStart', touchPoints: fingers(from)});
  for (let i = 1; i <= steps; ++i)
    await cdp.send('Input.dispatchTouchEvent', {type: 'touchMove', touchPoints: fingers(from + (to - from) * i / steps)});
  await cdp.send('Input.dispatchTouchEvent', {type: 'touchEnd', touchPoints: []});
}
