// The page's player (player.h): FK of both clips, quantised and base64'd, and the inline script.
#include "plot/player.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "plot/svg.h"
#include "skeleton/skeleton.h"

namespace mwarp::plot::player {

namespace {

using svg::Escape;

std::string Base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) |
                            std::uint32_t{bytes[i + 2]};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    std::uint32_t v = std::uint32_t{bytes[i]} << 16;
    if (i + 1 < bytes.size()) v |= std::uint32_t{bytes[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void PutF32(float v, std::vector<std::uint8_t>* out) {
  std::uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<std::uint8_t>(u >> (8 * b)));
}

void PutI16(std::int16_t v, std::vector<std::uint8_t>* out) {
  const auto u = static_cast<std::uint16_t>(v);
  out->push_back(static_cast<std::uint8_t>(u & 0xff));
  out->push_back(static_cast<std::uint8_t>(u >> 8));
}

std::string Vec(const Vec3& v) {
  return fmt::format("[{:.6g},{:.6g},{:.6g}]", v.x(), v.y(), v.z());
}

// Every frame's points (joints, then End Sites), world frame.
std::vector<Vec3> Points(const skeleton::Skeleton& sk, std::span<const double> values, int frames,
                         int points) {
  std::vector<Vec3> out;
  out.reserve(U(frames) * U(points));
  const auto n = U(sk.num_channels());
  skeleton::Pose pose;
  for (int f = 0; f < frames; ++f) {
    skeleton::ComputePose(sk, values.subspan(U(f) * n, n), &pose);
    for (int j = 0; j < sk.size(); ++j) out.push_back(pose.p_world[U(j)]);
    for (int j = 0; j < sk.size(); ++j) {
      if (sk.joint(j).has_end_site) out.push_back(pose.EndSite(sk, j));
    }
  }
  return out;
}

constexpr const char* kScript = R"JS(
(function () {
  'use strict';
  var el = document.getElementById('mwarp-player-data');
  var sec = document.getElementById('player');
  if (!el || !sec || !window.HTMLCanvasElement) return;
  var D = JSON.parse(el.textContent);
  function dec(s, T) {
    var bin = atob(s), u = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new T(u.buffer);
  }
  var N = D.frames, P = D.parents.length, q = D.q;
  var rootO = dec(D.root_o, Float32Array), relO = dec(D.rel_o, Int16Array);
  var rootE = dec(D.root_e, Float32Array), relE = dec(D.rel_e, Int16Array);
  var editAt = new Int32Array(N).fill(-1), n = 0;
  D.spans.forEach(function (s) { for (var f = s[0]; f <= s[1]; f++) editAt[f] = n++; });
  function points(edited, f) {
    var R = rootO, Q = relO, i = f;
    if (edited && editAt[f] >= 0) { R = rootE; Q = relE; i = editAt[f]; }
    var out = new Array(P), b = i * P * 3;
    for (var k = 0; k < P; k++) {
      out[k] = [R[3 * i] + q * Q[b + 3 * k], R[3 * i + 1] + q * Q[b + 3 * k + 1],
                R[3 * i + 2] + q * Q[b + 3 * k + 2]];
    }
    return out;
  }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function add(a, b, k) { return [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function unit(a) { var l = Math.sqrt(dot(a, a)) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
  var up = D.up, A = cross(D.h1, up), B = D.h1;
  var $ = function (id) { return document.getElementById(id); };
  var canvas = $('mw-canvas'), ctx = canvas.getContext('2d');
  var scrub = $('mw-scrub'), label = $('mw-time'), playBtn = $('mw-play');
  var speedSel = $('mw-speed'), followBox = $('mw-follow'), ghostBox = $('mw-ghost');
  var keySel = $('mw-key');
  var st = {frame: 0, playing: false, speed: 1, yaw: 0.6, pitch: 0.3, zoom: 1,
            follow: D.follow, ghost: true, t0: 0, f0: 0};
  var W = 0, H = 0;
  function resize() {
    var w = Math.max(320, Math.min(sec.clientWidth || 880, 1100));
    var dpr = window.devicePixelRatio || 1;
    W = Math.round(w); H = Math.round(Math.min(460, Math.max(300, w * 0.5)));
    canvas.style.width = W + 'px'; canvas.style.height = H + 'px';
    canvas.width = Math.round(W * dpr); canvas.height = Math.round(H * dpr);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    st.zoom = st.zoom0 = 0.8 * H / D.span;
  }
  function camera(edited) {
    var f = [Math.cos(st.pitch) * Math.cos(st.yaw), Math.cos(st.pitch) * Math.sin(st.yaw),
             Math.sin(st.pitch)];
    var fwd = unit(add(add(add([0, 0, 0], A, f[0]), B, f[1]), up, f[2]));
    var r = unit(cross(up, fwd)), s = cross(fwd, r);
    var t = D.center.slice();
    if (st.follow) {
      var root = edited[0];
      t = add(root, up, dot(D.center, up) - dot(root, up));
    }
    return {r: r, s: s, t: t, zoom: st.zoom, cx: W / 2, cy: H / 2, width: W, height: H};
  }
  function project(c, p) {
    var d = [p[0] - c.t[0], p[1] - c.t[1], p[2] - c.t[2]];
    return [c.cx + c.zoom * dot(d, c.r), c.cy - c.zoom * dot(d, c.s)];
  }
  function figure(c, pts, color, width) {
    var xy = pts.map(function (p) { return project(c, p); });
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineCap = 'round';
    ctx.beginPath();
    for (var k = 0; k < P; k++) {
      var pa = D.parents[k];
      if (pa < 0) continue;
      ctx.moveTo(xy[pa][0], xy[pa][1]); ctx.lineTo(xy[k][0], xy[k][1]);
    }
    ctx.stroke();
    ctx.fillStyle = color;
    for (var j = 0; j < D.joints; j++) {
      ctx.beginPath(); ctx.arc(xy[j][0], xy[j][1], width * 0.9, 0, 2 * Math.PI); ctx.fill();
    }
    return xy;
  }
  function draw() {
    var f = st.frame, po = points(false, f), pe = points(true, f), c = camera(pe);
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = '#fbfbfb'; ctx.fillRect(0, 0, W, H);
    // The ground: a grid in the plane at the lowest point of the original, around the target.
    var g = add(c.t, up, D.ground - dot(c.t, up)), step = D.grid, m = 12;
    var e1 = A, e2 = B;
    var o1 = Math.round(dot(g, e1) / step) * step - dot(g, e1);
    var o2 = Math.round(dot(g, e2) / step) * step - dot(g, e2);
    ctx.strokeStyle = '#dcdcdc'; ctx.lineWidth = 1; ctx.beginPath();
    for (var i = -m; i <= m; i++) {
      var a = add(add(g, e1, o1 + i * step), e2, o2 - m * step);
      var b = add(add(g, e1, o1 + i * step), e2, o2 + m * step);
      var pa = project(c, a), pb = project(c, b);
      ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]);
      a = add(add(g, e2, o2 + i * step), e1, o1 - m * step);
      b = add(add(g, e2, o2 + i * step), e1, o1 + m * step);
      pa = project(c, a); pb = project(c, b);
      ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]);
    }
    ctx.stroke();
    // Targets of the keys whose window holds the frame; the key's own frame bold;
    // under the figures, so a met target's cross frames its joint.
    D.keys.forEach(function (k) {
      if (f < k.a || f > k.b) return;
      var p = project(c, k.t), r = f === k.f ? 7 : 4.5;
      ctx.strokeStyle = '#d95f02'; ctx.lineWidth = f === k.f ? 2.5 : 1.5; ctx.beginPath();
      ctx.moveTo(p[0] - r, p[1] - r); ctx.lineTo(p[0] + r, p[1] + r);
      ctx.moveTo(p[0] - r, p[1] + r); ctx.lineTo(p[0] + r, p[1] - r); ctx.stroke();
    });
    var drawn = {original: null, edited: null};
    if (st.ghost) drawn.original = figure(c, po, 'rgba(150,150,150,0.55)', 3.2);
    drawn.edited = figure(c, pe, '#0b2e6b', 1.8);
    if (!st.ghost) drawn.original = po.map(function (p) { return project(c, p); });
    api.camera = c; api.drawn = drawn;
    var secs = (f * D.dt).toFixed(3);
    label.textContent = 'frame ' + f + ' / ' + (N - 1) + ' \u00b7 ' + secs + ' s';
    sec.setAttribute('data-frame', String(f));
    if (+scrub.value !== f) scrub.value = String(f);
    cursors.forEach(function (cu) {
      var on = f >= cu.f0 && f <= cu.f1;
      cu.line.setAttribute('visibility', on ? 'visible' : 'hidden');
      if (on) {
        var x = cu.x0 + (cu.f1 > cu.f0 ? (f - cu.f0) / (cu.f1 - cu.f0) : 0) * (cu.x1 - cu.x0);
        cu.line.setAttribute('x1', x.toFixed(1)); cu.line.setAttribute('x2', x.toFixed(1));
      }
    });
  }
  var pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; draw(); });
  }
  function setFrame(f) {
    f = Math.max(0, Math.min(N - 1, Math.round(f)));
    st.frame = f;
    if (st.playing) { st.t0 = performance.now(); st.f0 = f; }
    draw();
  }
  function tick(now) {
    if (!st.playing) return;
    var f = st.f0 + (now - st.t0) / 1000 * st.speed / D.dt;
    if (f > N - 1) { st.t0 = now; st.f0 = 0; f = 0; }
    var whole = Math.floor(f);
    if (whole !== st.frame) { st.frame = whole; draw(); }
    requestAnimationFrame(tick);
  }
  function play(on) {
    if (on === st.playing) return;
    st.playing = on;
    playBtn.textContent = on ? 'pause' : 'play';
    if (on) {
      st.t0 = performance.now(); st.f0 = st.frame >= N - 1 ? 0 : st.frame;
      requestAnimationFrame(tick);
    }
  }
  var api = window.mwarpPlayer = {
    setFrame: setFrame, play: function () { play(true); }, pause: function () { play(false); },
    get frame() { return st.frame; }, get playing() { return st.playing; },
    frames: N, frameTime: D.dt, camera: null, drawn: null, project: project,
    points: points
  };
  // The time cursor of every frame chart; hovering a chart moves the frame.
  var cursors = [];
  Array.prototype.forEach.call(document.querySelectorAll('svg[data-cursor]'), function (svg) {
    var v = svg.getAttribute('data-cursor').split(' ').map(Number);
    var line = document.createElementNS(svg.namespaceURI, 'line');
    line.setAttribute('class', 'cursor');
    line.setAttribute('y1', String(v[4])); line.setAttribute('y2', String(v[5]));
    svg.appendChild(line);
    cursors.push({f0: v[0], f1: v[1], x0: v[2], x1: v[3], line: line});
    svg.addEventListener('mousemove', function (e) {
      var box = svg.getBoundingClientRect(), vb = svg.viewBox.baseVal;
      var x = (e.clientX - box.left) * (vb && vb.width ? vb.width / box.width : 1);
      if (x < v[2] || x > v[3]) return;
      if (st.playing) play(false);
      setFrame(v[0] + (x - v[2]) / (v[3] - v[2]) * (v[1] - v[0]));
    });
  });
  scrub.addEventListener('input', function () { setFrame(+scrub.value); });
  playBtn.addEventListener('click', function () { play(!st.playing); });
  $('mw-prev').addEventListener('click', function () { play(false); setFrame(st.frame - 1); });
  $('mw-next').addEventListener('click', function () { play(false); setFrame(st.frame + 1); });
  speedSel.addEventListener('change', function () {
    st.speed = +speedSel.value; if (st.playing) { st.t0 = performance.now(); st.f0 = st.frame; }
  });
  followBox.checked = st.follow;
  followBox.addEventListener('change', function () { st.follow = followBox.checked; draw(); });
  ghostBox.addEventListener('change', function () { st.ghost = ghostBox.checked; draw(); });
  if (keySel) keySel.addEventListener('change', function () {
    if (keySel.value !== '') { play(false); setFrame(+keySel.value); }
  });
  function jumpKey(dir) {
    var fs = D.keys.map(function (k) { return k.f; }).sort(function (a, b) { return a - b; });
    var f = st.frame, to = null;
    fs.forEach(function (k) {
      if (dir > 0 && k > f && to === null) to = k;
      if (dir < 0 && k < f) to = k;
    });
    if (to !== null) { play(false); setFrame(to); }
  }
  // Rows of the constraint table: their frame link jumps the player there.
  Array.prototype.forEach.call(document.querySelectorAll('a[data-frame]'), function (a) {
    a.addEventListener('click', function (e) {
      e.preventDefault(); play(false); setFrame(+a.getAttribute('data-frame'));
      sec.scrollIntoView({block: 'start'});
    });
  });
  var drag = null;
  canvas.addEventListener('pointerdown', function (e) {
    drag = {x: e.clientX, y: e.clientY, yaw: st.yaw, pitch: st.pitch};
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', function (e) {
    if (!drag) return;
    st.yaw = drag.yaw - (e.clientX - drag.x) * 0.01;
    st.pitch = Math.max(-1.45, Math.min(1.45, drag.pitch + (e.clientY - drag.y) * 0.01));
    redraw();
  });
  canvas.addEventListener('pointerup', function () { drag = null; });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault(); st.zoom *= Math.exp(-e.deltaY * 0.0015); redraw();
  }, {passive: false});
  document.addEventListener('keydown', function (e) {
    var tag = (e.target && e.target.tagName) || '';
    if (tag === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
    if (tag === 'SELECT' || tag === 'TEXTAREA' || e.ctrlKey || e.metaKey || e.altKey) return;
    var k = e.key, big = e.shiftKey ? 10 : 1;
    if (k === ' ' || k === 'k') play(!st.playing);
    else if (k === 'ArrowLeft' || k === ',') { play(false); setFrame(st.frame - big); }
    else if (k === 'ArrowRight' || k === '.') { play(false); setFrame(st.frame + big); }
    else if (k === 'Home') setFrame(0);
    else if (k === 'End') setFrame(N - 1);
    else if (k === '[') jumpKey(-1);
    else if (k === ']') jumpKey(1);
    else if (k === 'f') { followBox.checked = st.follow = !st.follow; draw(); }
    else if (k === 'g') { ghostBox.checked = st.ghost = !st.ghost; draw(); }
    else if (k === '+' || k === '=') { st.zoom *= 1.2; draw(); }
    else if (k === '-') { st.zoom /= 1.2; draw(); }
    else if (k === 'a') { st.yaw += 0.15; draw(); }
    else if (k === 'd') { st.yaw -= 0.15; draw(); }
    else if (k === 'w') { st.pitch = Math.min(1.45, st.pitch + 0.1); draw(); }
    else if (k === 's') { st.pitch = Math.max(-1.45, st.pitch - 0.1); draw(); }
    else if (k === '0') { st.yaw = 0.6; st.pitch = 0.3; st.zoom = st.zoom0; draw(); }
    else return;
    if (tag !== 'INPUT' || k === ' ') e.preventDefault();
  });
  window.addEventListener('resize', function () { resize(); draw(); });
  sec.hidden = false;
  resize();
  setFrame(D.start);
  document.documentElement.setAttribute('data-player', 'ready');
})();
)JS";

}  // namespace

const char* const kStyle =
    "#player{margin:8px 0 4px}#player canvas{display:block;border:1px solid #bbb;"
    "touch-action:none;cursor:grab}.mw-bar{display:flex;flex-wrap:wrap;gap:6px 10px;"
    "align-items:center;margin:4px 0;font-size:12px}.mw-bar button{min-width:52px}"
    "#mw-time{font-variant-numeric:tabular-nums;min-width:190px}.mw-scrub{position:relative;"
    "max-width:1100px}.mw-scrub svg{display:block;width:100%;height:12px}"
    ".mw-scrub input{width:100%;margin:0}.mwwin{fill:#000;fill-opacity:.12}.mwkey{fill:#d95f02}"
    "line.cursor{stroke:#c2185b;stroke-width:1.2;pointer-events:none}\n"
    "@media print{#player{display:none}}\n";

std::string CursorAttrs(double f0, double f1, double x0, double x1, double y0, double y1) {
  return fmt::format(" data-cursor=\"{} {} {} {} {} {}\"", svg::Num(f0, 9), svg::Num(f1, 9),
                     svg::Px(x0), svg::Px(x1), svg::Px(y0), svg::Px(y1));
}

std::string Section(const Input& in) {
  const skeleton::Skeleton& sk = in.figure->skeleton();
  const int joints = sk.size();
  const auto n = U(sk.num_channels());
  const int frames = n > 0 ? static_cast<int>(in.original.size() / n) : 0;
  if (frames == 0 || joints == 0) return "";
  std::vector<int> parents;
  for (int j = 0; j < joints; ++j) parents.push_back(sk.joint(j).parent);
  for (int j = 0; j < joints; ++j) {
    if (sk.joint(j).has_end_site) parents.push_back(j);
  }
  const int points = static_cast<int>(parents.size());
  const std::vector<Vec3> po = Points(sk, in.original, frames, points);
  const std::vector<Vec3> pe = Points(sk, in.edited, frames, points);
  double reach = 1e-9;
  for (const std::vector<Vec3>* p : {&po, &pe}) {
    for (int f = 0; f < frames; ++f) {
      const Vec3& root = (*p)[U(f) * U(points)];
      for (int k = 0; k < points; ++k) {
        reach = std::max(reach, ((*p)[U(f) * U(points) + U(k)] - root).cwiseAbs().maxCoeff());
      }
    }
  }
  // The step as printed, so the script decodes with exactly the value that encoded.
  const std::string q_text = fmt::format("{:.9g}", reach / 32000.0);
  const double q = std::strtod(q_text.c_str(), nullptr);
  struct Frame {
    std::vector<std::uint8_t> root, rel;
  };
  const auto encode = [&](const std::vector<Vec3>& p, int f) {
    Frame out;
    const Vec3 root = p[U(f) * U(points)];
    for (int a = 0; a < 3; ++a) PutF32(static_cast<float>(root[a]), &out.root);
    for (int k = 0; k < points; ++k) {
      const Vec3 d = p[U(f) * U(points) + U(k)] - root;
      for (int a = 0; a < 3; ++a) {
        const double v = std::clamp(std::round(d[a] / q), -32767.0, 32767.0);
        PutI16(static_cast<std::int16_t>(v), &out.rel);
      }
    }
    return out;
  };
  std::vector<std::uint8_t> root_o, rel_o, root_e, rel_e;
  std::string spans;
  int span_start = -1;
  for (int f = 0; f <= frames; ++f) {
    bool differs = false;
    if (f < frames) {
      Frame a = encode(po, f), b = encode(pe, f);
      root_o.insert(root_o.end(), a.root.begin(), a.root.end());
      rel_o.insert(rel_o.end(), a.rel.begin(), a.rel.end());
      differs = a.root != b.root || a.rel != b.rel;
      if (differs) {
        root_e.insert(root_e.end(), b.root.begin(), b.root.end());
        rel_e.insert(rel_e.end(), b.rel.begin(), b.rel.end());
      }
    }
    if (differs && span_start < 0) span_start = f;
    if (!differs && span_start >= 0) {
      spans += fmt::format("{}[{},{}]", spans.empty() ? "" : ",", span_start, f - 1);
      span_start = -1;
    }
  }
  // The view: the original root path's bounds, the figure's height around it.
  Vec3 lo = po[0], hi = po[0];
  double ground = po[0].dot(in.up);
  for (int f = 0; f < frames; ++f) {
    const Vec3& root = po[U(f) * U(points)];
    lo = lo.cwiseMin(root);
    hi = hi.cwiseMax(root);
    for (int k = 0; k < points; ++k)
      ground = std::min(ground, po[U(f) * U(points) + U(k)].dot(in.up));
  }
  const double travel = (hi - lo).norm();
  const bool follow = travel > 1.5 * in.height;
  const Vec3 center = 0.5 * (lo + hi);
  const double span = follow ? 1.3 * in.height : travel + 1.3 * in.height;
  const double grid = std::pow(10.0, std::floor(std::log10(std::max(in.height, 1e-9) / 2.0)));
  int start = 0;
  if (!in.marks.empty()) start = in.marks.front().frame;
  std::string keys;
  for (const Mark& m : in.marks) {
    keys += fmt::format("{}{{\"f\":{},\"a\":{},\"b\":{},\"t\":{}}}", keys.empty() ? "" : ",",
                        m.frame, m.first, m.last, Vec(m.target));
  }
  std::string parent_list;
  for (const int p : parents) parent_list += fmt::format("{}{}", parent_list.empty() ? "" : ",", p);
  const double dt = in.figure->clip().frame_time;

  std::string s =
      "<section id=\"player\" hidden>\n<h2>Player</h2>\n<p class=\"note\">The original (grey, "
      "ghosted) and the edited figure (dark) together; crosses: the targets of the keys whose "
      "window holds the frame. Drag to orbit, wheel or +/\u2212 to zoom. Keys: space play/pause, "
      "\u2190/\u2192 step (shift: 10), [ ] previous/next key, Home/End, f follow the root, g "
      "ghost, a/d w/s orbit, 0 reset view.</p>\n";
  s += "<canvas id=\"mw-canvas\" width=\"880\" height=\"420\" aria-label=\"player: the original "
       "and the edited figure\"></canvas>\n";
  // The scrub bar, with the windows and keys marked (viewBox: one unit per frame).
  std::string marks;
  for (const Mark& m : in.marks) {
    marks += fmt::format("<rect class=\"mwwin\" x=\"{}\" y=\"0\" width=\"{}\" height=\"12\"/>",
                         m.first, m.last - m.first + 1);
  }
  for (const Mark& m : in.marks) {
    marks += fmt::format("<rect class=\"mwkey\" x=\"{}\" y=\"0\" width=\"{}\" height=\"12\"/>",
                         m.frame, svg::Num(std::max(1.0, frames / 400.0), 4));
  }
  s += fmt::format(
      "<div class=\"mw-scrub\"><svg viewBox=\"0 0 {} 12\" preserveAspectRatio=\"none\" "
      "aria-hidden=\"true\">{}</svg><input type=\"range\" id=\"mw-scrub\" min=\"0\" max=\"{}\" "
      "step=\"1\" value=\"{}\" aria-label=\"frame\"></div>\n",
      frames, marks, frames - 1, start);
  s += "<div class=\"mw-bar\"><button type=\"button\" id=\"mw-play\">play</button>"
       "<button type=\"button\" id=\"mw-prev\" aria-label=\"previous frame\">\u25c0 1</button>"
       "<button type=\"button\" id=\"mw-next\" aria-label=\"next frame\">1 \u25b6</button>"
       "<span id=\"mw-time\"></span><label>speed <select id=\"mw-speed\">"
       "<option value=\"0.1\">0.1\u00d7</option><option value=\"0.25\">0.25\u00d7</option>"
       "<option value=\"0.5\">0.5\u00d7</option><option value=\"1\" selected>1\u00d7</option>"
       "<option value=\"2\">2\u00d7</option></select></label>"
       "<label><input type=\"checkbox\" id=\"mw-follow\"> follow root</label>"
       "<label><input type=\"checkbox\" id=\"mw-ghost\" checked> original</label>";
  if (!in.marks.empty()) {
    s += "<label>key <select id=\"mw-key\"><option value=\"\">jump to\u2026</option>";
    for (const Mark& m : in.marks) {
      s += fmt::format("<option value=\"{}\">{} (frame {})</option>", m.frame, Escape(m.label),
                       m.frame);
    }
    s += "</select></label>";
  }
  s += "</div>\n";
  s += fmt::format(
      "<script type=\"application/json\" id=\"mwarp-player-data\">{{\"frames\":{},\"dt\":{:.9g},"
      "\"joints\":{},\"parents\":[{}],\"up\":{},\"h1\":{},\"q\":{},\"ground\":{:.6g},"
      "\"center\":{},\"span\":{:.6g},\"grid\":{:.6g},\"follow\":{},\"start\":{},\"keys\":[{}],"
      "\"spans\":[{}],\"root_o\":\"{}\",\"rel_o\":\"{}\",\"root_e\":\"{}\",\"rel_e\":\"{}\"}}"
      "</script>\n",
      frames, dt, joints, parent_list, Vec(in.up), Vec(in.h1), q_text, ground, Vec(center), span,
      grid, follow ? "true" : "false", start, keys, spans, Base64(root_o), Base64(rel_o),
      Base64(root_e), Base64(rel_e));
  s += "</section>\n";
  return s;
}

// The script, placed at the end of the body (after every chart it moves a cursor on).
std::string Script() { return std::string("<script>") + kScript + "</script>\n"; }

}  // namespace mwarp::plot::player
