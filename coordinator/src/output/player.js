// gaitfarm's walk player: draws each walk of the JSON data in #walks as a
// stick figure in pitch (side) and roll (front) view, one slice every
// slice_s seconds. Frames: [step, side, foot xyz, hip xyz, free hip xyz,
// free foot xyz] in mm (world frame: x forward, y sideways, z up).
(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var LEGS = ["#0072b2", "#d55e00"];
  var W = 760, H = 330, GROUND = 300, PITCH_W = 460, ROLL_X = 480;
  function el(tag, attrs, parent) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function html(tag, attrs, parent) {
    var e = document.createElement(tag);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function player(box, walk, index) {
    var frames = walk.frames, n = frames.length;
    if (n === 0) { return; }
    var top = 1, ys = 0, i, f;
    for (i = 0; i < n; i++) {
      f = frames[i];
      top = Math.max(top, f[7], f[10], f[13]);
      ys += f[3];
    }
    var s = 0.85 * GROUND / top;            // px per mm
    var midY = ys / n;
    var svg = el("svg", { viewBox: "0 0 " + W + " " + H, width: W, height: H,
                          role: "img", "aria-label": walk.title });
    box.insertBefore(svg, box.firstChild);
    var clip = el("clipPath", { id: "walk-clip-" + index }, el("defs", {}, svg));
    el("rect", { x: 0, y: 0, width: PITCH_W, height: H }, clip);
    el("rect", { x: 0, y: 0, width: PITCH_W, height: H, fill: "#fafaf8", stroke: "#ccc" }, svg);
    el("rect", { x: ROLL_X, y: 0, width: W - ROLL_X, height: H, fill: "#fafaf8", stroke: "#ccc" }, svg);
    var label = function (x, text) {
      el("text", { x: x, y: 16, "font-size": 13, fill: "#444" }, svg).textContent = text;
    };
    label(8, "pitch (side view): forward x, height z");
    label(ROLL_X + 8, "roll (front view): sideways y, height z");
    // A 100 mm scale bar in each view.
    [[8, "100 mm"], [ROLL_X + 8, "100 mm"]].forEach(function (b) {
      el("line", { x1: b[0], y1: H - 8, x2: b[0] + 100 * s, y2: H - 8, stroke: "#444",
                   "stroke-width": 2 }, svg);
      el("text", { x: b[0] + 100 * s + 6, y: H - 4, "font-size": 11, fill: "#444" },
         svg).textContent = b[1];
    });
    // The world of the pitch view: terrain, ticks every 50 mm, footprints.
    var view = el("g", { "clip-path": "url(#walk-clip-" + index + ")" }, svg);
    var world = el("g", {}, view);
    var path = [], lo = Infinity, hi = -Infinity;
    walk.terrain.forEach(function (p) {
      lo = Math.min(lo, p[0]); hi = Math.max(hi, p[0]);
      if (p[1] === null) {
        if (path.length) { world.appendChild(ground(path)); }
        path = [];
      } else {
        path.push(p[0] * s + "," + (GROUND - p[1] * s));
      }
    });
    if (path.length) { world.appendChild(ground(path)); }
    function ground(points) {
      return el("polyline", { points: points.join(" "), fill: "none", stroke: "#7a6a55",
                              "stroke-width": 2 });
    }
    for (var t = Math.ceil(lo / 50) * 50; t <= hi; t += 50) {
      el("line", { x1: t * s, y1: GROUND + 2, x2: t * s, y2: GROUND + 7, stroke: "#aaa" }, world);
    }
    var prints = [];
    for (i = 0; i < n; i++) {
      f = frames[i];
      if (i === 0 || f[0] !== frames[i - 1][0]) {
        prints.push(el("circle", { cx: f[2] * s, cy: GROUND - f[4] * s, r: 2.5,
                                   fill: LEGS[f[1] > 0 ? 0 : 1], opacity: 0.5 }, world));
      }
    }
    // The roll view's ground: the terrain's height under the support foot.
    var rollGround = el("line", { x1: ROLL_X, y1: GROUND, x2: W, y2: GROUND, stroke: "#7a6a55",
                                  "stroke-width": 2 }, svg);
    function heightAt(x) {
      var t = walk.terrain;
      for (var k = 1; k < t.length; k++) {
        if (x <= t[k][0] && t[k - 1][1] !== null && t[k][1] !== null) {
          var a = t[k - 1], b = t[k];
          return b[0] > a[0] ? a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]) : b[1];
        }
      }
      return 0;
    }
    function limb(parent, colour) {
      return el("polyline", { fill: "none", stroke: colour, "stroke-width": 4,
                              "stroke-linecap": "round", "stroke-linejoin": "round" }, parent);
    }
    var pitch = { support: limb(view, LEGS[0]), pelvis: limb(view, "#222"),
                  free: limb(view, LEGS[1]) };
    var roll = { support: limb(svg, LEGS[0]), pelvis: limb(svg, "#222"),
                 free: limb(svg, LEGS[1]) };
    var controls = html("div", { "class": "controls" }, box);
    var button = html("button", { type: "button" }, controls);
    var slider = html("input", { type: "range", min: 0, max: n - 1, value: 0,
                                 "aria-label": "slice" }, controls);
    var out = html("output", {}, controls);
    var current = 0, timer = null, hold = 0;
    box.setAttribute("data-frames", n);
    function draw(k) {
      var f = frames[k];
      var cam = f[5];
      var px = function (j) {
        return (PITCH_W / 2 + (f[j] - cam) * s) + "," + (GROUND - f[j + 2] * s);
      };
      var rx = function (j) {
        return (ROLL_X + (W - ROLL_X) / 2 + (f[j + 1] - midY) * s) + "," + (GROUND - f[j + 2] * s);
      };
      world.setAttribute("transform", "translate(" + (PITCH_W / 2 - cam * s) + ",0)");
      var g = GROUND - heightAt(f[2]) * s;
      rollGround.setAttribute("y1", g);
      rollGround.setAttribute("y2", g);
      var sup = LEGS[f[1] > 0 ? 0 : 1], fr = LEGS[f[1] > 0 ? 1 : 0];
      [[pitch, px], [roll, rx]].forEach(function (v) {
        v[0].support.setAttribute("points", v[1](2) + " " + v[1](5));
        v[0].pelvis.setAttribute("points", v[1](5) + " " + v[1](8));
        v[0].free.setAttribute("points", v[1](8) + " " + v[1](11));
        v[0].support.setAttribute("stroke", sup);
        v[0].free.setAttribute("stroke", fr);
      });
      for (var p = 0; p < prints.length; p++) {
        prints[p].setAttribute("visibility", p <= f[0] ? "visible" : "hidden");
      }
      current = k;
      slider.value = k;
      box.setAttribute("data-slice", k);
      out.textContent = "slice " + k + " / " + (n - 1) + " · t = " +
        (k * walk.slice_s).toFixed(2) + " s · step " + f[0];
    }
    function tick() {
      if (current + 1 < n) { draw(current + 1); return; }
      // Hold the last frame for a second, then start again.
      hold += 1;
      if (hold * walk.slice_s >= 1) { hold = 0; draw(0); }
    }
    function play() {
      if (timer === null) { timer = setInterval(tick, walk.slice_s * 1000); }
      button.textContent = "Pause";
      box.setAttribute("data-playing", "true");
    }
    function pause() {
      if (timer !== null) { clearInterval(timer); timer = null; }
      button.textContent = "Play";
      box.setAttribute("data-playing", "false");
    }
    button.addEventListener("click", function () { if (timer === null) { play(); } else { pause(); } });
    slider.addEventListener("input", function () { pause(); draw(parseInt(slider.value, 10)); });
    draw(0);
    play();
  }
  var walks = JSON.parse(document.getElementById("walks").textContent);
  walks.forEach(function (walk, index) {
    var box = document.querySelector('figure.walk[data-walk="' + walk.name + '"]');
    if (box) { player(box, walk, index); }
  });
}());
