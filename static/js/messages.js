// Messages in the page (API errors in plain words, hints). Each stays a few seconds and can
// be dismissed; the container is an aria-live region so screen readers announce it.

const host = () => document.getElementById("messages");

export function notify(text, kind = "error", { timeout = 6000 } = {}) {
  const box = host();
  if (!box || !text) return;
  const msg = document.createElement("div");
  msg.className = `message ${kind}`;
  msg.dataset.kind = kind;
  const span = document.createElement("span");
  span.textContent = text.charAt(0).toUpperCase() + text.slice(1);
  const close = document.createElement("button");
  close.type = "button";
  close.textContent = "✕";
  close.setAttribute("aria-label", "Dismiss message");
  close.addEventListener("click", () => msg.remove());
  msg.append(span, close);
  box.append(msg);
  while (box.children.length > 4) box.firstElementChild.remove();
  if (timeout) setTimeout(() => msg.remove(), timeout);
}
