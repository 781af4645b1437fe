// Number fields act when the user stops typing (or leaves the field / presses Enter); while
// they type, `data-editing` keeps the model's updates from overwriting what they typed.

export function onNumber(input, fn, delay = 450) {
  let timer = null;
  const fire = () => {
    clearTimeout(timer);
    timer = null;
    if (document.activeElement !== input) delete input.dataset.editing;
    fn();
  };
  input.addEventListener("input", () => {
    input.dataset.editing = "true";
    clearTimeout(timer);
    timer = setTimeout(fire, delay);
  });
  input.addEventListener("blur", () => delete input.dataset.editing);
  input.addEventListener("change", fire);
}
