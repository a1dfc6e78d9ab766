// estimate.js - the "estimate" section: an image from the file picker, a drop or GET /sample goes
// to POST /estimate; the answer is shown as the photograph with the silhouette overlaid, the
// /render SVG of the pose, the pose table, the distance, the candidates and the timings.
// Only the newest request counts: a new image aborts the one in flight (and a sample still being
// drawn), and the previous answer leaves the page when the new image is shown.

import { ApiError, estimate, getJSON, renderURL, request } from "./api.js";
import { centroid, drawOverlay, inlineSVG } from "./svg.js";
import { fillPoseTable, settingsText } from "./table.js";

const $ = (id) => document.getElementById(id);

function fmtMs(x) {
  return `${x < 10 ? x.toFixed(1) : Math.round(x)} ms`;
}

function randomSeed() {
  const a = new Uint32Array(1);
  crypto.getRandomValues(a);
  return a[0];
}

export function setupEstimate(model, views, onUsePose) {
  const colors = Object.fromEntries(model.parts.map((p) => [p.name, p.color]));
  const el = {
    file: $("file"), drop: $("drop"), sample: $("sample"), status: $("est-status"),
    error: $("est-error"), result: $("est-result"), photo: $("photo"), overlay: $("overlay"),
    showOverlay: $("show-overlay"), svg: $("est-svg"), caption: $("est-caption"),
    table: $("pose-table").tBodies[0], facts: $("est-facts"), candidates: $("candidates"),
    note: $("sample-note"), use: $("use-pose"), strategy: $("strategy"), k: $("k"),
    budget: $("budget"),
  };
  let gen = 0, controller = null, photoURL = null, answer = null, best = null, shown = 0;
  let sampleCtl = null; // the sample being drawn, if any

  function showError(err, what = "") {
    el.error.hidden = !err;
    const text = err ? (err instanceof ApiError ? err.readable : String(err.message || err)) : "";
    el.error.textContent = what && text ? `${what}: ${text}` : text;
  }

  // The previous answer leaves with its photograph: nothing of it may stay beside the new one.
  function clearAnswer() {
    answer = best = null;
    shown = 0;
    el.candidates.replaceChildren();
    el.svg.replaceChildren();
    el.overlay.replaceChildren();
    el.caption.textContent = "";
    el.facts.replaceChildren();
    el.table.replaceChildren();
    el.use.disabled = true;
  }

  function cancelSample() {
    if (sampleCtl) sampleCtl.abort();
    sampleCtl = null;
  }

  function fact(name, value) {
    const dt = document.createElement("dt"), dd = document.createElement("dd");
    dt.textContent = name;
    dd.textContent = value;
    return [dt, dd];
  }

  function fillFacts(ans, i, roundTrip) {
    const t = ans.timings_ms || {}, seg = ans.segmentation || {};
    const d = i ? ans.candidates[i].distance : ans.distance;
    el.facts.replaceChildren(
      ...fact("Distance", d.toFixed(4)),
      ...fact("Strategy",
              `${ans.strategy}, budget ${ans.budget}, ${ans.renders} renders${ans.exact ? ", exact" : ""}`),
      ...fact("Glove parts found", `${(seg.parts_found || []).join(", ") || "none"} (${seg.hand_pixels} px)`),
      ...fact("Timings", `decode ${fmtMs(t.decode)}, segment ${fmtMs(t.segment)}, ` +
              `search ${fmtMs(t.search)}, total ${fmtMs(t.total)}; round trip ${fmtMs(roundTrip)}`));
    el.facts.dataset.distance = String(d);
  }

  function fillCandidates(ans) {
    const items = ans.candidates.map((c, i) => {
      const li = document.createElement("li");
      const b = document.createElement("button");
      b.type = "button";
      b.className = "candidate";
      b.dataset.index = String(i);
      b.setAttribute("aria-pressed", String(i === 0));
      b.setAttribute("aria-label",
                     `Candidate ${i + 1}: ${settingsText(c.pose, model)}, distance ${c.distance.toFixed(4)}`);
      const img = document.createElement("img");
      img.src = renderURL(c.pose);
      img.alt = "";
      img.loading = "lazy";
      const cap = document.createElement("span");
      cap.textContent = `#${i + 1} · ${c.distance.toFixed(3)}`;
      b.append(img, cap);
      b.addEventListener("click", () => show(i));
      li.append(b);
      return li;
    });
    el.candidates.replaceChildren(...items);
  }

  // Shows candidate i (0 = the answer): its SVG, its silhouette on the photograph, its table.
  // Resolves true when drawn (or overtaken by another candidate), false when a request failed.
  async function show(i) {
    if (!answer) return false;
    const my = gen, ans = answer, pose = i ? ans.candidates[i].pose : ans.pose;
    shown = i;
    for (const b of el.candidates.querySelectorAll("button"))
      b.setAttribute("aria-pressed", String(b.dataset.index === String(i)));
    fillPoseTable(el.table, pose, model, views);
    fillFacts(ans, i, answer.roundTrip);
    el.svg.setAttribute("aria-busy", "true");
    try {
      const [svgText, polys, answerPolys] = await Promise.all([
        request(renderURL(pose)).then((r) => r.text()),
        i === 0 && best ? best : getJSON(renderURL(pose, { format: "json" })),
        // a candidate is placed by the answer's centroid: if the answer's own drawing has not
        // arrived (a candidate clicked at once), its polygons are fetched here too
        i && !best ? getJSON(renderURL(ans.pose, { format: "json" })) : best,
      ]);
      if (my !== gen || ans !== answer) return false;
      if (!best) best = i === 0 ? polys : answerPolys;
      if (shown !== i) return true;
      showError(null); // an earlier candidate's failure is not this drawing's
      const label = `${i ? `Candidate ${i + 1}` : "Reconstructed pose"}: ${settingsText(pose, model)}`;
      el.svg.replaceChildren(inlineSVG(svgText, label));
      el.caption.textContent =
        i ? `Candidate ${i + 1} of ${ans.candidates.length}` : "Reconstructed pose (best answer)";
      let m = ans.overlay.matrix.slice();
      if (i && best) {
        // overlay.matrix places the answer; a candidate is laid over with the same scale, its
        // centroid where the answer's centroid lands.
        const [bx, by] = centroid(best), [cx, cy] = centroid(polys), dx = bx - cx, dy = by - cy;
        m[4] += m[0] * dx + m[2] * dy;
        m[5] += m[1] * dx + m[3] * dy;
      }
      const seg = ans.segmentation;
      drawOverlay(el.overlay, polys, m, seg.width, seg.height, colors);
      el.overlay.dataset.aligned = i && best ? "centroid" : "matrix";
      return true;
    } catch (err) {
      if (my !== gen || ans !== answer) return false;
      showError(err, i ? `Candidate ${i + 1}'s drawing` : "The answer's drawing");
      if (shown === i) { // no drawing of the last one shown stays beside this one's table
        el.svg.replaceChildren();
        el.overlay.replaceChildren();
        el.caption.textContent = "";
      }
      return false;
    } finally {
      el.svg.removeAttribute("aria-busy");
    }
  }

  async function run(blob, label) {
    if (controller) controller.abort();
    controller = new AbortController();
    const my = ++gen;
    showError(null);
    clearAnswer();
    el.status.textContent = `Estimating the pose in ${label}…`;
    el.result.setAttribute("aria-busy", "true");
    if (photoURL) URL.revokeObjectURL(photoURL);
    photoURL = URL.createObjectURL(blob);
    el.photo.src = photoURL;
    el.photo.alt = `The uploaded image: ${label}`;
    const t0 = performance.now();
    try {
      const params = { k: el.k.value, budget: el.budget.value, strategy: el.strategy.value };
      const ans = await estimate(blob, params, controller.signal);
      if (my !== gen) return;
      ans.roundTrip = performance.now() - t0;
      answer = ans;
      best = null;
      el.use.disabled = false;
      fillCandidates(ans);
      el.result.hidden = false;
      const drawn = await show(0);
      if (my !== gen) return;
      const what = `${settingsText(ans.pose, model)} (distance ${ans.distance.toFixed(4)})`;
      el.status.textContent = drawn
        ? `Estimated ${label}: ${what}.`
        : `The pose of ${label} is ${what}, but its drawing could not be loaded.`;
    } catch (err) {
      if (err && err.name === "AbortError") return;
      if (my !== gen) return;
      el.result.hidden = true;
      el.status.textContent = `No estimate for ${label}.`;
      showError(err);
    } finally {
      if (my === gen) el.result.removeAttribute("aria-busy");
    }
  }

  function takeFile(file) {
    if (!file) return;
    cancelSample(); // the file is newer than a sample still on its way
    el.note.textContent = "";
    run(file, file.name || "the image");
  }

  el.file.addEventListener("change", () => {
    takeFile(el.file.files[0]);
    el.file.value = ""; // choosing the same file again fires change again
  });
  for (const ev of ["dragenter", "dragover"])
    el.drop.addEventListener(ev, (e) => {
      e.preventDefault();
      el.drop.classList.add("over");
    });
  for (const ev of ["dragleave", "dragend"])
    el.drop.addEventListener(ev, () => el.drop.classList.remove("over"));
  el.drop.addEventListener("drop", (e) => {
    e.preventDefault();
    el.drop.classList.remove("over");
    const files = e.dataTransfer && e.dataTransfer.files;
    if (!files || !files.length)
      return showError(new Error("nothing to read in what was dropped: drop an image file"));
    takeFile(files[0]);
  });
  // a file dropped beside the zone must not replace the page
  window.addEventListener("dragover", (e) => e.preventDefault());
  window.addEventListener("drop", (e) => e.preventDefault());

  el.sample.addEventListener("click", async () => {
    cancelSample();
    const ctl = (sampleCtl = new AbortController());
    const seed = randomSeed();
    showError(null);
    el.status.textContent = `Drawing sample ${seed}…`;
    try {
      const resp = await request(`/sample?seed=${seed}`, { signal: ctl.signal });
      const blob = await resp.blob();
      if (ctl !== sampleCtl) return; // a newer click or file took over
      sampleCtl = null;
      let truth = null;
      try {
        truth = JSON.parse(resp.headers.get("X-Handpose-Truth") || "null");
      } catch {
        truth = null;
      }
      el.note.textContent = truth && truth.nearest
        ? `Sample ${seed}: drawn with roll ${truth.roll.toFixed(1)}°, nearest database settings ` +
          `${settingsText(truth.nearest, model)}.`
        : `Sample ${seed}.`;
      el.note.dataset.seed = String(seed);
      await run(blob, `sample ${seed}`);
    } catch (err) {
      // a newer click or file took over (an abort can also surface as another error while an
      // error answer's body is being read)
      if (ctl !== sampleCtl || ctl.signal.aborted) return;
      sampleCtl = null;
      el.status.textContent = "";
      showError(err);
    }
  });

  el.showOverlay.addEventListener("change", () => {
    el.overlay.classList.toggle("off", !el.showOverlay.checked);
  });
  el.use.addEventListener("click", () => {
    if (!answer) return;
    onUsePose(shown ? answer.candidates[shown].pose : answer.pose);
  });
}
