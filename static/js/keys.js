// Keyboard shortcuts and the help overlay.

const TYPING = new Set(["text", "number", "search", "email", "password", "url"]);

function typingInto(el) {
  if (!el) return false;
  if (el.tagName === "TEXTAREA" || el.tagName === "SELECT" || el.isContentEditable) return true;
  return el.tagName === "INPUT" && TYPING.has(el.type);
}

export function installShortcuts(actions) {
  const help = document.getElementById("help");
  const toggleHelp = () => (help.open ? help.close() : help.showModal());
  document.getElementById("btn-help").addEventListener("click", toggleHelp);

  const keyMap = {
    " ": actions.playPause,
    s: actions.step,
    r: actions.reset,
    w: actions.runToStart,
    p: actions.plan,
    b: actions.robotWalk,
    c: actions.clearPath,
    f: actions.fit,
    "?": toggleHelp,
    // the tools in the toolbar's order
    1: () => actions.tool("wall"),
    2: () => actions.tool("erase"),
    3: () => actions.tool("cost"),
    4: () => actions.tool("start"),
    5: () => actions.tool("goal"),
    6: () => actions.tool("movers"),
    7: () => actions.tool("pan"),
    "[": () => actions.brush(-1),
    "]": () => actions.brush(+1),
  };

  document.addEventListener("keydown", (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (typingInto(e.target)) return;
    if (help.open && e.key !== "?") return; // the dialog handles Esc itself
    if (document.getElementById("glossary").open) return; // (as the glossary does)
    const fn = keyMap[e.key.length === 1 ? e.key.toLowerCase() : e.key] || keyMap[e.key];
    if (!fn) return;
    e.preventDefault();
    fn();
  });
  // A focused button would also "click" on Space's keyup; the shortcut already ran.
  document.addEventListener("keyup", (e) => {
    if (e.key === " " && !typingInto(e.target) && e.target.tagName === "BUTTON") e.preventDefault();
  });
}
