// page_test.mjs - the page (web/) in headless Chromium against the real `handpose serve` over a
// small database. Checks what a person sees against what the API answers for the same input:
// the pose table and overlay after an upload (file picker and drop), a candidate click (also
// before the answer's own drawing arrived), nothing of an answer left while the next is pending,
// a failed candidate's message cleared by the next drawing, a file chosen while a sample is on
// its way winning over it, the answer's drawing failing, a slider
// moved by keyboard, the 422 of an impossible combination, the message for a non-image upload,
// the sample button, labels on every control and no sideways scrolling at phone width.
// Screenshots go to $HP_OUT.
//
// Environment (set by CMakeLists.txt): HP_HANDPOSE (the binary), HP_WEB (the page's folder),
// HP_OUT (this test's build folder). Exit 0 only when every check passed.

import { spawn, execFileSync } from "node:child_process";
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { createRequire } from "node:module";
import { join } from "node:path";
import { strict as assert } from "node:assert";

const CHROMIUM = "/usr/bin/chromium";
const FINGERS = ["thumb", "index", "middle", "ring", "pinky"];
let serverLog = null; // the server's stderr, printed when a check fails
const SEED = 7; // a synthetic photograph whose glove segments into all six parts

function need(name) {
  const v = process.env[name];
  if (!v) throw new Error(`${name} is not set (run through ctest)`);
  return v;
}

function loadPlaywright() {
  const require = createRequire(import.meta.url);
  try {
    return require("playwright-core");
  } catch {
    throw new Error("playwright-core is missing: run `npm ci` in tests/browser (tests/run.sh does)");
  }
}

// Starts the server on an ephemeral port; resolves with {proc, base} once it says where it listens.
function startServer(bin, db, web) {
  return new Promise((resolve, reject) => {
    const proc = spawn(bin, ["serve", "--db", db, "--listen", "127.0.0.1:0", "--web", web,
                             "--threads", "2"], { stdio: ["ignore", "ignore", "pipe"] });
    let log = "", started = false;
    const timer = setTimeout(() => reject(new Error(`the server did not start:\n${log}`)), 120000);
    proc.stderr.on("data", (d) => {
      log += d;
      const m = !started && /listening on http:\/\/\S+ \(port (\d+)\)/.exec(log);
      if (m) {
        started = true;
        clearTimeout(timer);
        resolve({ proc, base: `http://127.0.0.1:${m[1]}`, log: () => log });
      }
    });
    proc.on("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`the server exited (${code}) before listening:\n${log}`));
    });
  });
}

function stopServer(proc) {
  return new Promise((resolve) => {
    if (proc.exitCode !== null) return resolve(proc.exitCode);
    proc.removeAllListeners("exit");
    proc.on("exit", (code, sig) => resolve(code ?? sig));
    proc.kill("SIGTERM");
  });
}

async function apiEstimate(base, bytes, type) {
  const form = new FormData();
  form.append("image", new Blob([bytes], { type }), "upload");
  const r = await fetch(`${base}/estimate?k=5`, { method: "POST", body: form });
  return { status: r.status, body: await r.json() };
}

function renderQuery(p) {
  return `view=${p.view}&roll=${p.roll}&` + FINGERS.map((f) => `${f}=${p[f]}`).join("&");
}

// Area-weighted centroid of a /render JSON answer (mm, y up): triangles fanned from the first
// vertex of each ring, so a different formula from the page's shoelace sums.
function centroid(render) {
  let a = 0, cx = 0, cy = 0;
  for (const pg of render.polygons)
    for (const ring of pg.rings)
      for (let i = 1; i + 1 < ring.length; i++) {
        const [o, p, q] = [ring[0], ring[i], ring[i + 1]];
        const w = ((p[0] - o[0]) * (q[1] - o[1]) - (q[0] - o[0]) * (p[1] - o[1])) / 2;
        a += w;
        cx += (w * (o[0] + p[0] + q[0])) / 3;
        cy += (w * (o[1] + p[1] + q[1])) / 3;
      }
  return [cx / a, cy / a];
}

// Waits until the estimate's status line starts with `prefix`.
function waitStatus(page, prefix) {
  return page.waitForFunction((p) => document.getElementById("est-status").textContent.startsWith(p),
                              prefix);
}

// The table's rows as {part: {setting, joints: {name: deg}}}.
function readTable(page) {
  return page.$$eval("#pose-table tbody tr", (rows) => Object.fromEntries(rows.map((tr) => [
    tr.dataset.part,
    {
      setting: tr.querySelector(".setting").textContent,
      joints: Object.fromEntries([...tr.querySelectorAll(".joint")]
        .map((s) => [s.dataset.joint, Number(s.dataset.deg)])),
    },
  ])));
}

// The table must show exactly these settings (names and joint angles from /model).
function checkTableAgainst(table, pose, joints, model, what) {
  assert.equal(table.view.setting, `#${pose.view}`, `${what}: view`);
  assert.equal(table.roll.setting, `${Number(pose.roll.toFixed(2))}°`, `${what}: roll`);
  for (const f of FINGERS) {
    const s = model.parts.find((p) => p.name === f).settings[pose[f]];
    assert.equal(table[f].setting, s.name, `${what}: ${f} setting`);
    assert.deepEqual(table[f].joints, s.joints_deg, `${what}: ${f} joint angles`);
    if (joints) {
      const { setting, ...deg } = joints[f];
      assert.equal(table[f].setting, setting, `${what}: ${f} setting against the API's joints`);
      assert.deepEqual(table[f].joints, deg, `${what}: ${f} joint angles against the API's joints`);
    }
  }
}

async function main() {
  const bin = need("HP_HANDPOSE"), web = need("HP_WEB"), out = need("HP_OUT");
  if (!existsSync(CHROMIUM))
    throw new Error(`${CHROMIUM} is missing: install Debian's chromium (tests/run.sh does)`);
  const { chromium } = loadPlaywright();
  mkdirSync(out, { recursive: true });
  const tmp = mkdtempSync(join(out, "run-"));
  const db = join(tmp, "hand.db"), img = join(tmp, "glove.png");
  let server = null, ctx = null;
  try {
    execFileSync(bin, ["build", "--out", db, "--views", "4", "--index-stride", "50"],
                 { stdio: ["ignore", "inherit", "inherit"] });
    execFileSync(bin, ["synth", "--random", String(SEED), "-o", img],
                 { stdio: ["ignore", "ignore", "inherit"] });
    server = await startServer(bin, db, web);
    serverLog = server.log;
    const { base } = server;
    const model = await (await fetch(`${base}/model`)).json();
    const bytes = readFileSync(img);
    const api = await apiEstimate(base, bytes, "image/png");
    assert.equal(api.status, 200, `POST /estimate: ${JSON.stringify(api.body)}`);

    ctx = await chromium.launchPersistentContext(join(tmp, "profile"), {
      executablePath: CHROMIUM,
      headless: true,
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync"],
      viewport: { width: 1200, height: 900 },
    });
    const page = ctx.pages()[0] || (await ctx.newPage());
    page.setDefaultTimeout(180000);
    const pageErrors = [];
    page.on("pageerror", (e) => pageErrors.push(e.message));

    // 1. the page starts: model loaded, the render panel drawn
    await page.goto(`${base}/`);
    await page.waitForSelector("body[data-ready=true]");
    await page.waitForSelector("#explore-svg svg path");

    // 2. upload; the table, distance, candidates and overlay are the API's answer
    await page.setInputFiles("#file", img);
    await waitStatus(page, "Estimated ");
    await page.waitForSelector("#est-svg svg path");
    checkTableAgainst(await readTable(page), api.body.pose, api.body.joints, model, "upload");
    assert.equal(Number(await page.getAttribute("#est-facts", "data-distance")), api.body.distance);
    assert.equal(await page.locator("#candidates button").count(), api.body.candidates.length);
    const svgText = await (await fetch(`${base}/render?${renderQuery(api.body.pose)}`)).text();
    const parts = [...svgText.matchAll(/<title>([^<]*)<\/title>/g)].map((m) => m[1]);
    assert.deepEqual(await page.$$eval("#est-svg svg path", (ps) => ps.map((p) => p.dataset.part)), parts,
                     "the inline SVG holds the /render SVG's paths");
    const seg = api.body.segmentation;
    assert.equal(await page.getAttribute("#overlay", "viewBox"), `0 0 ${seg.width} ${seg.height}`);
    assert.equal(await page.getAttribute("#overlay g", "transform"),
                 `matrix(${api.body.overlay.matrix.join(" ")})`);
    assert.equal(await page.locator("#overlay path").count(), parts.length);
    assert.equal(await page.getAttribute("#overlay", "data-aligned"), "matrix");
    assert.match(await page.textContent("#est-facts"), /decode .* segment .* search .* total /);

    // 3. a candidate's thumbnail shows that candidate
    const c1 = api.body.candidates[1];
    await page.click("#candidates button[data-index='1']");
    await page.waitForSelector("#candidates button[data-index='1'][aria-pressed=true]");
    await page.waitForSelector("#overlay[data-aligned=centroid]");
    checkTableAgainst(await readTable(page), c1.pose, null, model, "candidate 2");
    // laid over with the answer's scale, its centroid where the answer's centroid lands
    const [bestPolys, c1Polys] = await Promise.all([api.body.pose, c1.pose].map(async (p) =>
      (await fetch(`${base}/render?${renderQuery(p)}&format=json`)).json()));
    const m0 = api.body.overlay.matrix;
    const m1 = (await page.getAttribute("#overlay g", "transform")).slice(7, -1).split(" ").map(Number);
    const apply = (m, [x, y]) => [m[0] * x + m[2] * y + m[4], m[1] * x + m[3] * y + m[5]];
    const [p0, p1] = [apply(m0, centroid(bestPolys)), apply(m1, centroid(c1Polys))];
    assert.deepEqual(m1.slice(0, 4), m0.slice(0, 4), "the candidate keeps the answer's scale");
    assert.ok(Math.hypot(p0[0] - p1[0], p0[1] - p1[1]) < 1e-6, `centroids meet: ${p0} vs ${p1}`);
    assert.equal(Number(await page.getAttribute("#est-facts", "data-distance")), c1.distance);
    assert.match(await page.textContent("#est-caption"), /Candidate 2/);

    // 3b. a candidate clicked while the answer's own drawing is still on its way is laid over
    // by the answer's centroid all the same (it had fallen back to the bare matrix)
    const answerJSON = (u) => u.pathname === "/render" && u.search === `?${renderQuery(api.body.pose)}&format=json`;
    let release;
    const held = new Promise((r) => (release = r));
    await page.route(answerJSON, async (route) => {
      await held;
      await route.continue();
    });
    // step 3's list goes first, so that only the new answer's buttons can be clicked
    await page.evaluate(() => document.getElementById("candidates").replaceChildren());
    await page.setInputFiles("#file", img);
    // candidate 3, so that nothing step 3 left on the page can pass for its drawing
    await page.waitForSelector("#candidates button[data-index='2'][aria-pressed=false]");
    await page.click("#candidates button[data-index='2']");
    release();
    await waitStatus(page, "Estimated ").catch(async (e) => {
      throw new Error(`${e.message}; status: ${await page.textContent("#est-status")}`);
    });
    await page.waitForFunction(() => /Candidate 3/.test(document.getElementById("est-caption").textContent));
    await page.unroute(answerJSON);
    assert.equal(await page.getAttribute("#overlay", "data-aligned"), "centroid", "clicked at once");
    const c2Polys = await (await fetch(`${base}/render?${renderQuery(api.body.candidates[2].pose)}&format=json`)).json();
    const m2 = (await page.getAttribute("#overlay g", "transform")).slice(7, -1).split(" ").map(Number);
    const p2 = apply(m2, centroid(c2Polys));
    assert.ok(Math.hypot(p0[0] - p2[0], p0[1] - p2[1]) < 1e-6, `centroids meet at once: ${p0} vs ${p2}`);

    // 3d. while a new photograph is being estimated, nothing of the previous answer stays (its
    // silhouette was drawn over the new photograph, and its candidates could still be clicked)
    const estimateURL = (u) => u.pathname === "/estimate";
    let releaseEstimate;
    const heldEstimate = new Promise((r) => (releaseEstimate = r));
    await page.route(estimateURL, async (route) => {
      await heldEstimate;
      await route.continue();
    });
    await page.setInputFiles("#file", img);
    await waitStatus(page, "Estimating ");
    assert.equal(await page.locator("#candidates button").count(), 0, "old candidates while pending");
    assert.equal(await page.locator("#overlay path").count(), 0, "old overlay while pending");
    assert.equal(await page.locator("#est-svg svg").count(), 0, "old drawing while pending");
    assert.ok(await page.isDisabled("#use-pose"), "the old answer cannot be opened while pending");
    releaseEstimate();
    await waitStatus(page, "Estimated ");
    await page.unroute(estimateURL);
    assert.ok(await page.isEnabled("#use-pose"));

    // 3e. a candidate whose drawing failed says which; the next one drawn clears the message
    const cand2SVG = (u) => u.pathname === "/render" && u.search === `?${renderQuery(api.body.candidates[1].pose)}`;
    await page.route(cand2SVG, (route) => route.fulfill({
      status: 500, contentType: "application/json",
      body: JSON.stringify({ error: { code: "internal", message: "no drawing today" } }) }));
    await page.click("#candidates button[data-index='1']");
    await page.waitForSelector("#est-error:not([hidden])");
    assert.match(await page.textContent("#est-error"), /^Candidate 2's drawing: no drawing today/);
    await page.unroute(cand2SVG);
    await page.click("#candidates button[data-index='2']");
    await page.waitForFunction(() => /Candidate 3/.test(document.getElementById("est-caption").textContent));
    await page.waitForSelector("#overlay path");
    assert.ok(await page.isHidden("#est-error"), "the failed candidate's message is gone");

    // 3c. the answer's drawing failing leaves no earlier drawing beside its table, and says so
    const answerSVG = (u) => u.pathname === "/render" && u.search === `?${renderQuery(api.body.pose)}`;
    await page.route(answerSVG, (route) => route.fulfill({
      status: 500, contentType: "application/json",
      body: JSON.stringify({ error: { code: "internal", message: "the drawing failed" } }) }));
    await page.setInputFiles("#file", img);
    await waitStatus(page, "The pose of ");
    await page.unroute(answerSVG);
    assert.match(await page.textContent("#est-status"), /but its drawing could not be loaded/);
    assert.equal(await page.locator("#est-svg svg").count(), 0, "no stale drawing");
    assert.equal(await page.locator("#overlay path").count(), 0, "no stale overlay");
    assert.match(await page.textContent("#est-error"), /the drawing failed/);

    // 4. a slider moved with the keyboard redraws from /render
    const before = await page.innerHTML("#explore-svg");
    await page.focus("#ex-index");
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction(() => /index=1/.test(document.getElementById("explore-svg").dataset.url || ""));
    const after = await page.innerHTML("#explore-svg");
    assert.notEqual(after, before, "the SVG changed with the slider");
    assert.equal(await page.textContent("#ex-index-value"),
                 model.parts.find((p) => p.name === "index").settings[1].name);
    const moved = { view: 0, roll: 0, thumb: 0, index: 1, middle: 0, ring: 0, pinky: 0 };
    const want = await (await fetch(`${base}/render?${renderQuery(moved)}`)).text();
    assert.equal(await page.$$eval("#explore-svg svg path",
                                   (ps) => ps.map((p) => p.getAttribute("d")).join("|")),
                 [...want.matchAll(/ d="([^"]*)"/g)].map((m) => m[1]).join("|"), "the drawing is /render's");

    // 5. an impossible combination shows the service's 422 message
    const bad = { view: 0, roll: 0, thumb: 5, index: 7, middle: 7, ring: 0, pinky: 0 };
    const r422 = await fetch(`${base}/render?${renderQuery(bad)}`);
    assert.equal(r422.status, 422, "the combination is impossible");
    const msg422 = (await r422.json()).error.message;
    await page.evaluate((p) => {
      for (const [k, v] of Object.entries(p)) {
        if (k === "roll") continue;
        const el = document.getElementById(`ex-${k}`);
        el.value = String(v);
        el.dispatchEvent(new Event("input", { bubbles: true }));
      }
    }, bad);
    await page.waitForSelector("#explore-error:not([hidden])");
    assert.equal(await page.textContent("#explore-error"), `${msg422} (HTTP 422, impossible_pose)`);
    assert.match(msg422, /collide: .*thumb/);
    assert.ok(await page.$("#explore-svg.stale svg"), "the last drawing stays, dimmed");
    await page.screenshot({ path: join(out, "page-render-error.png") });

    // 6. a file that is not an image gets the service's message, not a blank page
    const text = "these are notes, not a photograph\n";
    const api415 = await apiEstimate(base, Buffer.from(text), "text/plain");
    assert.equal(api415.status, 415);
    await page.setInputFiles("#file", { name: "notes.txt", mimeType: "text/plain", buffer: Buffer.from(text) });
    await page.waitForSelector("#est-error:not([hidden])");
    assert.equal(await page.textContent("#est-error"),
                 `${api415.body.error.message} (HTTP 415, ${api415.body.error.code})`);
    assert.ok(await page.isHidden("#est-result"));

    // 7. the same photograph dropped on the drop zone gives the same answer again
    await page.evaluate((b64) => {
      const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const dt = new DataTransfer();
      dt.items.add(new File([bin], "dropped.png", { type: "image/png" }));
      const ev = new DragEvent("drop", { dataTransfer: dt, bubbles: true, cancelable: true });
      document.getElementById("drop").dispatchEvent(ev);
    }, bytes.toString("base64"));
    await waitStatus(page, "Estimated dropped.png");
    assert.ok(await page.isHidden("#est-error"));
    checkTableAgainst(await readTable(page), api.body.pose, api.body.joints, model, "drop");

    // 8. "Try a sample": the seed it drew, estimated by the API, gives the same table
    await page.click("#sample");
    await waitStatus(page, "Estimated sample ");
    assert.ok(await page.isHidden("#est-error"));
    const seed = await page.getAttribute("#sample-note", "data-seed");
    const sample = await fetch(`${base}/sample?seed=${seed}`);
    const sampleApi = await apiEstimate(base, Buffer.from(await sample.arrayBuffer()), "image/png");
    assert.equal(sampleApi.status, 200);
    checkTableAgainst(await readTable(page), sampleApi.body.pose, sampleApi.body.joints, model,
                      `sample ${seed}`);
    await page.waitForSelector("#est-svg svg path");
    await page.screenshot({ path: join(out, "page.png"), fullPage: true });

    // 8b. a file chosen while a sample is still being drawn wins: the sample arriving later
    // does not replace its answer
    let releaseSample;
    const heldSample = new Promise((r) => (releaseSample = r));
    const sampleURL = (u) => u.pathname === "/sample";
    await page.route(sampleURL, async (route) => {
      await heldSample;
      await route.continue().catch(() => {}); // the page aborted it
    });
    await page.click("#sample");
    await waitStatus(page, "Drawing sample ");
    await page.setInputFiles("#file", img);
    await waitStatus(page, "Estimated glove.png");
    releaseSample();
    await page.waitForTimeout(1500);
    await page.unroute(sampleURL);
    assert.match(await page.textContent("#est-status"), /^Estimated glove\.png/, "the file's answer stays");
    assert.equal(await page.textContent("#sample-note"), "", "no sample note for the file");

    // 9. every control has a name; nothing scrolls sideways at phone width
    const unnamed = await page.$$eval("input, select, button, textarea", (els) => els
      .filter((e) => !(e.labels && e.labels.length) && !e.getAttribute("aria-label") && !e.textContent.trim())
      .map((e) => e.id || e.outerHTML.slice(0, 60)));
    assert.deepEqual(unnamed, [], "controls without a label");
    await page.setViewportSize({ width: 360, height: 780 });
    await page.waitForTimeout(200);
    const [sw, cw] = await page.evaluate(() => [document.documentElement.scrollWidth,
                                                 document.documentElement.clientWidth]);
    assert.ok(sw <= cw, `no horizontal scrolling at 360 px (content ${sw} px)`);
    await page.screenshot({ path: join(out, "page-phone.png"), fullPage: true });

    assert.deepEqual(pageErrors, [], "script errors on the page");
    await ctx.close();
    ctx = null;
    const code = await stopServer(server.proc);
    server = null;
    assert.equal(code, 0, "the server exits 0 on SIGTERM");
    console.log(`browser_page: all checks passed; screenshots in ${out}`);
  } finally {
    if (ctx) await ctx.close().catch(() => {});
    if (server) await stopServer(server.proc);
    rmSync(tmp, { recursive: true, force: true });
  }
}

main().catch((err) => {
  if (serverLog) console.error(`--- handpose serve's log ---\n${serverLog()}`);
  console.error(`browser_page: FAILED: ${err && err.stack ? err.stack : err}`);
  process.exit(1);
});
