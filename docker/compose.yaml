# handpose for a lab demo: `docker compose -f docker/compose.yaml up --build`, then
# http://localhost:8080. One stateless service over the read-only database built into the image.
services:
  handpose:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: handpose:latest
    # The service has no authentication: published on this host only. For other machines of
    # the lab, write "8080:8080".
    ports:
      - "127.0.0.1:8080:8080"
    # The service writes nothing: read-only root, a small tmpfs for anything a library might put
    # in /tmp, no capabilities, no privilege escalation.
    read_only: true
    tmpfs:
      - /tmp:size=16m,mode=1777
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    restart: unless-stopped
    stop_grace_period: 15s # SIGTERM drains in-flight requests (up to 10 s) before exiting
    # The image's own command, spelled out to tune it. Settings to add inside the list:
    #   "--threads", "4"    worker threads (default: the online cores the container sees; match
    #                       it to a CPU limit, which does not change that count)
    #   "--budget", "600"   renders one POST /estimate may spend unless its query asks for fewer
    #                       or more (the service's default is 300)
    #   "--max-budget", "5000"  the most a query may ask for (default 20000, about 1.5 s of a
    #                       worker; up to 200000, 15 s or more, which --timeout may cut); a
    #                       larger `budget` is a 400
    command: ["serve", "--db", "/var/lib/handpose/hand.db", "--listen", "0.0.0.0:8080", "--web", "/usr/share/handpose/web"]
