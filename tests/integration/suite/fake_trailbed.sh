#!/usr/bin/env bash
# Stands in for trailbed in the suite test: the scenario named aborts.yaml
# dies of SIGABRT, hangs.yaml never ends; any other runs the real trailbed
# ($REAL_TRAILBED) with the same arguments.
case "$(basename "${2:-}")" in
  aborts.yaml) kill -ABRT $$ ;;
  hangs.yaml) sleep 600 ;;
esac
exec "$REAL_TRAILBED" "$@"
