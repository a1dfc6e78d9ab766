// explore.js - the "render" panel: sliders for view, roll and each finger's setting (the ranges
// from GET /model and /views) redraw the pose from GET /render as they move. An impossible finger
// combination shows the service's 422 message and leaves the last good drawing, dimmed.

import { ApiError, FINGERS, renderURL, request } from "./api.js";
import { inlineSVG } from "./svg.js";
import { directionText, settingsText } from "./table.js";

const $ = (id) => document.getElementById(id);

function row(id, text, input, output) {
  const wrap = document.createElement("div");
  wrap.className = "control";
  const label = document.createElement("label");
  label.htmlFor = id;
  label.textContent = text;
  input.id = id;
  output.htmlFor = id;
  output.id = `${id}-value`;
  output.setAttribute("aria-live", "off");
  wrap.append(label, input, output);
  return wrap;
}

function slider(min, max, step, value) {
  const s = document.createElement("input");
  Object.assign(s, { type: "range", min, max, step, value });
  return s;
}

export function setupExplore(model, views) {
  const form = $("explore-form"), box = $("explore-svg"), error = $("explore-error");
  const link = $("explore-link"), status = $("explore-status");
  const nviews = model.views || views.length || 1;
  const view = slider(0, nviews - 1, 1, 0), viewOut = document.createElement("output");
  const roll = slider(0, 359, 1, 0), rollOut = document.createElement("output");
  const rollNum = document.createElement("input");
  Object.assign(rollNum, { type: "number", min: -360, max: 360, step: "any", value: 0 });
  rollNum.setAttribute("aria-label", "Roll in degrees, exact");
  const fingers = {};
  const controls = [row("ex-view", "View", view, viewOut)];
  const rollRow = row("ex-roll", "Roll (°)", roll, rollOut);
  rollRow.append(rollNum);
  controls.push(rollRow);
  for (const f of FINGERS) {
    const part = model.parts.find((p) => p.name === f);
    const s = slider(0, part.settings.length - 1, 1, 0);
    s.dataset.part = f;
    fingers[f] = { input: s, output: document.createElement("output"), part };
    controls.push(row(`ex-${f}`, f[0].toUpperCase() + f.slice(1), s, fingers[f].output));
  }
  form.replaceChildren(...controls);

  function pose() {
    const p = { view: Number(view.value), roll: Number(rollNum.value) || 0 };
    for (const f of FINGERS) p[f] = Number(fingers[f].input.value);
    return p;
  }

  function label() {
    const v = views[Number(view.value)];
    viewOut.value = `#${view.value} of ${nviews}: ${directionText(v && v.direction)}`;
    view.setAttribute("aria-valuetext", viewOut.value);
    rollOut.value = `${rollNum.value}°`;
    roll.setAttribute("aria-valuetext", rollOut.value);
    for (const f of FINGERS) {
      const { input, output, part } = fingers[f];
      const s = part.settings[Number(input.value)];
      output.value = s.name;
      input.setAttribute("aria-valuetext", s.name);
    }
  }

  let controller = null, timer = 0, gen = 0;
  async function draw() {
    const p = pose(), my = ++gen, url = renderURL(p);
    if (controller) controller.abort();
    controller = new AbortController();
    box.setAttribute("aria-busy", "true");
    try {
      const text = await (await request(url, { signal: controller.signal })).text();
      if (my !== gen) return;
      box.replaceChildren(inlineSVG(text, `Pose: view ${p.view}, roll ${p.roll}°, ${settingsText(p, model)}`));
      box.classList.remove("stale");
      box.dataset.url = url;
      error.hidden = true;
      error.textContent = "";
      link.href = url;
      status.textContent = `Drawn: ${settingsText(p, model)}.`;
    } catch (err) {
      if (err && err.name === "AbortError") return;
      if (my !== gen) return;
      box.classList.add("stale");
      error.hidden = false;
      error.textContent = err instanceof ApiError ? err.readable : String(err.message || err);
      status.textContent = "";
    } finally {
      if (my === gen) box.removeAttribute("aria-busy");
    }
  }

  // Slider drags fire many input events: draw at most every 40 ms, and always the last state.
  function schedule() {
    label();
    clearTimeout(timer);
    timer = setTimeout(draw, 40);
  }

  roll.addEventListener("input", () => {
    rollNum.value = roll.value;
  });
  rollNum.addEventListener("input", () => {
    const r = Number(rollNum.value);
    if (Number.isFinite(r)) roll.value = String(((Math.round(r) % 360) + 360) % 360);
  });
  form.addEventListener("input", schedule);
  form.addEventListener("submit", (e) => e.preventDefault());

  label();
  draw();

  // The estimate section hands a pose over with "Open in the render panel".
  return function setPose(p) {
    view.value = String(p.view);
    rollNum.value = String(p.roll ?? 0);
    roll.value = String(((Math.round(p.roll ?? 0) % 360) + 360) % 360);
    for (const f of FINGERS) fingers[f].input.value = String(p[f]);
    schedule();
    $("explore").scrollIntoView({ behavior: "smooth", block: "start" });
    view.focus({ preventScroll: true });
  };
}
