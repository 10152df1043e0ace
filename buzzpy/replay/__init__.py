"""Run recordings (``.bzr``) and the browser page that replays them."""
