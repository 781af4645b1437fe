// One colour per agent, used for its disc, its path and its goal marker alike: hues a golden
// angle apart (neighbouring indices far apart on the wheel), as "rgb(r, g, b)" strings.

const GOLDEN = 137.50776405003785;

function hslToRgb(h, s, l) {
  const k = (n) => (n + h / 30) % 12;
  const a = s * Math.min(l, 1 - l);
  const f = (n) => l - a * Math.max(-1, Math.min(k(n) - 3, Math.min(9 - k(n), 1)));
  return [f(0), f(8), f(4)].map((v) => Math.round(v * 255));
}

export function agentColour(i) {
  const hue = (i * GOLDEN + 12) % 360;
  const light = i % 2 === 0 ? 0.62 : 0.55;
  const [r, g, b] = hslToRgb(hue, 0.78, light);
  return `rgb(${r}, ${g}, ${b})`;
}
