// Steps of the customer's flow that several browser tests share: through consent and the scan to
// the body, and what the page's own objects say (window.scanstation, app/station.js).
import assert from 'node:assert/strict';
import {mkdirSync} from 'node:fs';
import {join} from 'node:path';
import {tap} from './browser.mjs';

export const kShots = process.env.SCANSTATION_SCREENSHOTS ?? join(process.env.TMPDIR ?? '/tmp', 'scanstation-ui-screens');
mkdirSync(kShots, {recursive: true});

export async function screenshot(page, name) {
  return page.screenshot({path: join(kShots, `${name}.png`)});
}

export const onScreen = (page, name, timeout = 10000) =>
  page.waitForSelector(`body[data-screen="${name}"]`, {timeout});

// With `shots`, a screenshot of each screen on the way, named after it.
export async function consentAndScan(page, shots = null) {
  await tap(page, page.getByRole('button', {name: 'Start'}));
  await onScreen(page, 'consent');
  if (shots) await screenshot(page, `${shots}-consent`);
  await tap(page, page.getByRole('button', {name: 'Yes, scan me'}));
  await onScreen(page, 'scan');
  if (shots) await screenshot(page, `${shots}-scan-pose`);
  await tap(page, page.getByRole('button', {name: 'I\'m ready'}));
  if (shots) {
    await page.waitForFunction(() => document.querySelector('[data-stage="capture"] progress').value > 0);
    await screenshot(page, `${shots}-scan-progress`);
  }
}

export async function scanToBody(page, shots = null) {
  await consentAndScan(page, shots);
  await onScreen(page, 'body', 180000);
  await page.waitForFunction(() => document.querySelectorAll('#measurements tr').length >= 5);
}

// The stage canvas's box in page pixels, and body mm -> page pixels through the app's viewer.
export async function stage(page) {
  const box = await page.locator('#viewer').boundingBox();
  return {
    box,
    toPage: async (points) => (await page.evaluate((pts) => pts.map((p) => window.scanstation.viewer.bodyToScreen(p)), points))
      .map(([x, y]) => [box.x + x, box.y + y]),
  };
}

// The scan's own token and id, as the page holds them.
export async function customer(page) {
  return page.evaluate(() => ({id: window.scanstation.session.scanId, token: window.scanstation.session.token}));
}

export async function apiGet(url, path, token) {
  const response = await fetch(url + path, {headers: token ? {Authorization: `Bearer ${token}`} : {}});
  return {status: response.status, body: response.headers.get('content-type')?.includes('json') ? await response.json() : await response.arrayBuffer()};
}

// The stage shows a body (and garments): most of its middle is coloured, not background.
export async function assertStageNotBlank(page, inspect, name) {
  const png = await screenshot(page, name);
  const {box} = await stage(page);
  const region = {x: Math.round(box.x + box.width * 0.3), y: Math.round(box.y + box.height * 0.1),
                  width: Math.round(box.width * 0.4), height: Math.round(box.height * 0.8)};
  const {coloured} = await inspect(page, png, {region});
  assert.ok(coloured > 0.1, `${name}: only ${(100 * coloured).toFixed(1)} % of the stage's middle shows anything`);
  return png;
}

// The staff's page (/staff) opened with `token`: typed, Open.
export async function openStaffPanel(page, token) {
  await page.getByLabel('Operator token').fill(token);
  await tap(page, page.getByRole('button', {name: 'Open'}));
}

// What the browser holds for the page's origin: nothing of a customer may be there.
export async function browserStorage(page) {
  return page.evaluate(async () => ({
    localStorage: localStorage.length, sessionStorage: sessionStorage.length, cookies: document.cookie,
    indexedDB: (await indexedDB.databases()).length, caches: (await caches.keys()).length,
  }));
}
export const kNothingStored = {localStorage: 0, sessionStorage: 0, cookies: '', indexedDB: 0, caches: 0};

// The stream `path` read raw, as any client on the station could, from `lastEventId` if given,
// until `until(text so far)` holds; the text read.
export async function readStream(url, path, {token, lastEventId, until}) {
  const headers = {Accept: 'text/event-stream'};
  if (token) headers.Authorization = `Bearer ${token}`;
  if (lastEventId !== undefined) headers['Last-Event-ID'] = String(lastEventId);
  const controller = new AbortController();
  const response = await fetch(url + path, {headers, signal: controller.signal});
  assert.equal(response.status, 200, `${path}: ${response.status}`);
  const decoder = new TextDecoder();
  let text = '';
  for await (const chunk of response.body) {
    text += decoder.decode(chunk, {stream: true});
    if (until(text)) break;
  }
  controller.abort();
  return text;
}
