// svg.js - the /render SVG inline on the page, and the answer's silhouette over the photograph.
//
// GET /render writes view-space millimetres with y negated (its paths run in y-down SVG space,
// viewBox included). GET /render?format=json gives the same polygons in millimetres with y up,
// which is the space overlay.matrix of POST /estimate maps onto the image's pixels
// (x' = a x + c y + e, y' = b x + d y + f, the SVG matrix() order).

const NS = "http://www.w3.org/2000/svg";

// Copies only <svg viewBox> and its <path fill fill-rule d><title> children from the service's
// SVG text into a fresh element: nothing else (no script, no foreign attributes) can reach the page.
export function inlineSVG(text, label) {
  const doc = new DOMParser().parseFromString(text, "image/svg+xml");
  const src = doc.documentElement;
  if (!src || src.namespaceURI !== NS || src.localName !== "svg")
    throw new Error("the render was not an SVG image");
  const svg = document.createElementNS(NS, "svg");
  const vb = src.getAttribute("viewBox");
  if (vb && /^[-+0-9.eE\s]+$/.test(vb)) svg.setAttribute("viewBox", vb);
  svg.setAttribute("role", "img");
  svg.setAttribute("aria-label", label);
  const title = document.createElementNS(NS, "title");
  title.textContent = label;
  svg.append(title);
  for (const p of src.querySelectorAll("path")) {
    const q = document.createElementNS(NS, "path");
    for (const a of ["fill", "fill-rule", "d"]) {
      const v = p.getAttribute(a);
      if (v !== null) q.setAttribute(a, v);
    }
    const t = p.querySelector("title");
    if (t) {
      q.dataset.part = t.textContent;
      const qt = document.createElementNS(NS, "title");
      qt.textContent = t.textContent;
      q.append(qt);
    }
    svg.append(q);
  }
  return svg;
}

// The area-weighted centroid (mm, y up) of a /render JSON answer, by the shoelace formula over
// every ring (holes run the other way and subtract).
export function centroid(render) {
  let a = 0, cx = 0, cy = 0;
  for (const pg of render.polygons)
    for (const ring of pg.rings)
      for (let i = 0; i < ring.length; i++) {
        const [x0, y0] = ring[i], [x1, y1] = ring[(i + 1) % ring.length];
        const w = x0 * y1 - x1 * y0;
        a += w;
        cx += (x0 + x1) * w;
        cy += (y0 + y1) * w;
      }
  return a ? [cx / (3 * a), cy / (3 * a)] : [0, 0];
}

// Redraws `svg` (over an image width x height) with the polygons of `render` placed by `matrix`.
export function drawOverlay(svg, render, matrix, width, height, colors) {
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  const g = document.createElementNS(NS, "g");
  g.setAttribute("transform", `matrix(${matrix.join(" ")})`);
  for (const pg of render.polygons) {
    const path = document.createElementNS(NS, "path");
    path.setAttribute("d", pg.rings
      .map((r) => "M" + r.map(([x, y]) => `${x} ${y}`).join(" L") + " Z").join(" "));
    path.setAttribute("fill", colors[pg.surface] || "#999999");
    path.setAttribute("fill-rule", "evenodd");
    path.setAttribute("vector-effect", "non-scaling-stroke");
    if (pg.surface) path.dataset.part = pg.surface;
    g.append(path);
  }
  svg.append(g);
}
